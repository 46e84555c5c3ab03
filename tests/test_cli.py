"""The `workbench` console script and its Hydra apps, as a user runs them."""

import subprocess

from .conftest import VENV_BIN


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


def test_bad_values_name_the_key_and_what_was_expected(tmp_path):
    out = _run("record", "cell.parts.hole.kind=washer", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0
    assert "cell.parts.hole.kind: unknown part kind 'washer', expected one of: block, hole, peg" in out.stderr
    out = _run("record", "demos=many", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "demos" in out.stderr and "Integer" in out.stderr
    out = _run("record", "cell=nowhere", f"hydra.run.dir={tmp_path}")
    assert out.returncode != 0 and "nowhere" in out.stderr and "gantry" in out.stderr


def test_record_prints_where_the_files_are(cli_recorded_run):
    run_dir, stdout = cli_recorded_run  # the command exited 0
    assert f"rerun {run_dir}/demo_000.rrd" in stdout and "demo_000.mcap" in stdout
    assert (run_dir / ".hydra" / "config.yaml").exists()


def test_view_and_recover_name_a_missing_file(tmp_path):
    for verb in ("view", "recover"):
        out = _run(verb, str(tmp_path / "gone.rrd"))
        assert out.returncode != 0 and "no such recording" in out.stderr, verb
