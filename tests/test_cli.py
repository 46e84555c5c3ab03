"""The `workbench` console script and its Hydra apps, as a user runs them: usage, `topics`, bad
values named, missing files named (no run is made; `workbench record`'s is in tests/e2e/test_record.py)."""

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


def test_topics_prints_the_table():
    out = _run("topics")
    assert out.returncode == 0 and "| `/wrench/{sensor}/filtered` |" in out.stdout


@pytest.mark.slow  # three `workbench record` starts: each imports the whole workbench (~5-9 s on 2 busy cores)
def test_bad_values_name_the_key_and_what_was_expected(tmp_path):
    out = _run("record", "cell.parts.hole.kind=washer", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0
    assert "cell.parts.hole.kind: unknown part kind 'washer', expected one of: block, hole, peg" in out.stderr
    out = _run("record", "demos=many", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "demos" in out.stderr and "Integer" in out.stderr
    out = _run("record", "cell=nowhere", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "nowhere" in out.stderr and "gantry" in out.stderr


def test_view_and_recover_name_a_missing_file(tmp_path):
    for verb in ("view", "recover"):
        out = _run(verb, str(tmp_path / "gone.rrd"))
        assert out.returncode != 0 and "no such recording" in out.stderr, verb
