"""`workbench report` (the Hydra app) on a recorded run."""

from __future__ import annotations

import subprocess

import pytest

from tests.conftest import VENV_BIN

WORKBENCH = VENV_BIN / "workbench"


def test_report_app(recorded_run, tmp_path):
    if not WORKBENCH.exists():
        pytest.skip(f"{WORKBENCH} missing: run `.venv/bin/pip install -e .`")
    out = subprocess.run([str(WORKBENCH), "report", f"run={recorded_run / 'demo_000.mcap'}",
                          f"reports_dir={tmp_path}", "keyframes=2"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    folder = tmp_path / "pick_insert" / recorded_run.name  # a folder per run
    assert (folder / "index.html").is_file() and (folder / "index.md").is_file()
    assert str(folder / "index.html") in out.stdout
