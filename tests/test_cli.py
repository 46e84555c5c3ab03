"""The `workbench` console script and its Hydra apps, as a user runs them: usage, `topics`, bad
values named, missing files named (no run is made; `workbench record`'s is in tests/e2e/test_record.py)."""

import os
import subprocess

import pytest

from tests.conftest import VENV_BIN


def _run(*args, timeout=120):
    return subprocess.run([str(VENV_BIN / "workbench"), *args], capture_output=True, text=True, timeout=timeout)


def test_usage_and_unknown_verb():
    out = _run("--help")
    assert out.returncode == 0 and "record" in out.stdout and "recover" in out.stdout
    bad = _run("fly")
    assert bad.returncode == 2 and "unknown verb 'fly'" in bad.stderr
    typo = _run("recrod")
    assert typo.returncode == 2 and "unknown verb 'recrod' (did you mean record?)" in typo.stderr


def _one_error(out, verb: str) -> str:
    """The `workbench VERB: error: ...` line of a refused command: exit 2, no traceback."""
    assert out.returncode == 2, (out.returncode, out.stderr[-2000:])
    assert "Traceback" not in out.stderr, out.stderr[-2000:]
    (line,) = [x for x in out.stderr.splitlines() if x.startswith(f"workbench {verb}: error: ")]
    return line.split(": error: ", 1)[1]


@pytest.mark.slow  # six `workbench` starts: each imports the whole workbench (~5-9 s on 2 busy cores)
def test_errors_are_one_line_with_a_suggestion_and_leave_no_run_folder(tmp_path):
    run = tmp_path / "run"
    assert _one_error(_run("record", "demoss=2", f"hydra.run.dir={run}"), "record") == \
        "demoss: not a setting of Config (did you mean demos?)"
    plus = _one_error(_run("record", "+demoss=2", f"hydra.run.dir={run}"), "record")
    assert plus.startswith("demoss: not a setting") and "did you mean demos?" in plus
    assert _one_error(_run("record", "demos=-1", f"hydra.run.dir={run}"), "record") == "demos: got -1, expected >= 1"
    assert _one_error(_run("record", "cell=precison", f"hydra.run.dir={run}"), "record").endswith(
        "(did you mean precision?)")
    assert not run.exists()  # refused before Hydra made the run folder
    bad_part = _one_error(_run("record", "cell.parts.hole.kind=washer", f"hydra.run.dir={run}"), "record")
    assert bad_part.startswith("cell.parts.hole.kind: unknown part kind 'washer'")
    assert not run.exists()  # found as the cell was built: the empty run folder is removed
    assert _one_error(_run("view"), "view") == "file: a value is required (workbench view FILE)"
    debug = subprocess.run([str(VENV_BIN / "workbench"), "record", "demos=-1", f"hydra.run.dir={run}"],
                           capture_output=True, text=True, timeout=120, env={**os.environ, "WORKBENCH_DEBUG": "1"})
    assert debug.returncode != 0 and "Traceback" in debug.stderr and "ConfigError" in debug.stderr


def test_topics_prints_the_table():
    out = _run("topics")
    assert out.returncode == 0 and "| `/wrench/{sensor}/filtered` |" in out.stdout


@pytest.mark.slow  # three `workbench record` starts: each imports the whole workbench (~5-9 s on 2 busy cores)
def test_bad_values_name_the_key_and_what_was_expected(tmp_path):
    out = _run("record", "cell.parts.hole.kind=washer", f"hydra.run.dir={tmp_path}")
    assert out.returncode == 2
    assert "cell.parts.hole.kind: unknown part kind 'washer', expected one of: block, hole, peg" in out.stderr
    out = _run("record", "demos=many", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "demos" in out.stderr and "Integer" in out.stderr
    out = _run("record", "cell=nowhere", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "nowhere" in out.stderr and "gantry" in out.stderr


def test_view_and_recover_name_a_missing_file(tmp_path):
    for verb in ("view", "recover"):
        out = _run(verb, str(tmp_path / "gone.rrd"))
        assert out.returncode != 0 and "no such recording" in out.stderr, verb
