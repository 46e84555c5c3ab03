"""The teleop layer (workbench.teleop) is generic: it imports no experiment and names none."""

from __future__ import annotations

import ast
import subprocess
import sys

from tests.conftest import ROOT

TELEOP_MODULES = ("workbench.teleop.keys", "workbench.teleop.operator", "workbench.teleop.session",
                  "workbench.teleop.console", "workbench.teleop.live")


def test_the_teleop_layer_imports_no_experiment_nor_names_one():
    """The experiment's parts come in its TeleopKit: importing the console loads no experiment (nor
    the experiment registry above it), and no teleop module compares with a cell or experiment name."""
    code = (f"import sys\nfor m in {TELEOP_MODULES!r}: __import__(m)\n"
            "print('\\n'.join(m for m in sys.modules if m == 'workbench.experiment' or m.startswith('workbench.experiments')))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert loaded.returncode == 0, loaded.stderr[-2000:]
    assert loaded.stdout.split() == []
    names = {"precision", "modular", "amp", "amp_hmm", "pick_insert"}
    for path in sorted((ROOT / "workbench" / "teleop").glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                modules = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                assert not any(m == "workbench.experiment" or m.startswith("workbench.experiments")
                               for m in modules), f"{path.name}:{node.lineno} imports {modules}"
            if isinstance(node, ast.Compare):
                constants = [c.value for c in ast.walk(node) if isinstance(c, ast.Constant)]
                assert not names & set(constants), f"{path.name}:{node.lineno} compares with {constants}"
