"""The `workbench` console script and its Hydra apps, as a user runs them: usage, `topics`, bad
values named, missing files named (no run is made; `workbench record`'s is in tests/e2e/test_record.py);
each verb's --help and the key comments it reads, bash completion in a real bash, the folder names."""

import dataclasses
import os
import shlex
import shutil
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
        assert out.returncode == 2 and "no such recording" in out.stderr, verb
        assert "Error executing job" not in out.stderr and "Traceback" not in out.stderr, verb


# --- help where users look (issue 17 item 2) ----------------------------------------------------

def _help(verb: str, capsys) -> str:
    from workbench.cli import main

    assert main([verb, "--help"]) == 0
    return capsys.readouterr().out


def _groups_section(text: str) -> str:
    start = text.find("config groups")
    return text[start:text.index("\nkeys (", start)] if start >= 0 else ""


def test_every_verb_has_a_help_with_its_purpose_argument_and_documented_keys(capsys):
    from workbench.cli import VERBS, experiment_verbs

    for verb in [*VERBS, *experiment_verbs()]:
        text = _help(verb, capsys)
        purpose = VERBS[verb][2] if verb in VERBS else experiment_verbs()[verb].help
        assert text.startswith(f"usage: workbench {verb}") and purpose in text, verb
        assert "== Config ==" not in text and "_target_" not in text, verb  # not Hydra's dump
        assert " schema" not in _groups_section(text) and "\n  schema" not in text, verb
    record = _help("record", capsys)
    assert len(record.splitlines()) < 560
    assert "usage: workbench record [KEY=VALUE ...] [--multirun]" in record
    # a documented key: its type, default, unit and comment, read from workbench/config.py
    assert any(line.startswith("  dt: float = 0.001 s") and "fixed time step" in line for line in record.splitlines())
    assert any(line.startswith("  demos: int = 3") and "demonstrations per run" in line for line in record.splitlines())
    assert "\ncell.cameras.NAME:  (CameraConfig)" in record
    groups = _groups_section(record)
    assert "*gantry" in groups and "precision_oblique" in groups and "joblib" in groups and "teleop:" not in record
    report = _help("report", capsys)
    assert "usage: workbench report [RUN]" in report and "RUN  sets run: a run directory" in report
    assert "reports_dir: str = reports" in report and "config groups" not in report  # report composes none
    assert "or experiment=NAME: the newest run of experiment NAME" in report
    view = _help("view", capsys)
    assert "usage: workbench view [FILE]" in view and "FILE  sets file: path of a .mcap or .rrd" in view
    assert "web: bool = false" in view and "web:" not in _help("recover", capsys)
    script = _help("run-script", capsys)
    assert "[SCRIPT]" in script and "demo=amp demos=1 name=run_script" in script
    from workbench.cli import main

    assert main(["help", "view"]) == 0 and capsys.readouterr().out == view  # `workbench help VERB`
    teleop = _help("teleop", capsys)
    assert "follows the config: teleop_${cell}" in teleop and "\n  demos:" not in teleop


def test_help_narrows_to_a_node_and_hydra_keeps_its_own(tmp_path):
    out = _run("record", "--help", "physics")
    assert out.returncode == 0 and "physics:  (PhysicsConfig)" in out.stdout and "CameraConfig" not in out.stdout
    job = _run("record", "--cfg", "job")  # Hydra's composed config, as before
    assert job.returncode == 0 and "recordings_dir: recordings" in job.stdout and "cameras:" in job.stdout


def _bash_complete(line: str) -> list[str]:
    """What bash offers for ``line`` (the cursor at its end): the emitted script's function run in a
    real bash, as bash runs it on <Tab> (COMP_LINE, COMP_POINT, COMP_WORDS, COMP_CWORD)."""
    words = line.split() + ([""] if line.endswith(" ") else [])
    script = f"""
source <("{VENV_BIN / 'workbench'}" completion bash)
COMP_LINE={shlex.quote(line)}; COMP_POINT=${{#COMP_LINE}}
COMP_WORDS=("{VENV_BIN / 'workbench'}" {' '.join(shlex.quote(w) for w in words[1:])}); COMP_CWORD={len(words) - 1}
_workbench
printf '%s\\n' "${{COMPREPLY[@]}}"
"""
    out = subprocess.run(["bash", "--norc", "-c", script], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return [w for w in out.stdout.splitlines() if w]


def test_bash_completes_verbs_groups_and_keys():
    assert _bash_complete("workbench rec") == ["record", "recover"]
    # bash splits at `=`: it completes the option after it
    assert _bash_complete("workbench record experiment=am") == ["amp_hmm"]
    assert _bash_complete("workbench record demo") == ["demo.", "demo=", "demos="]
    assert _bash_complete("workbench record physics.d") == ["physics.dt="]
    # a dict's entries from the config the line composes: the precision cell's cameras
    assert _bash_complete("workbench record cell=precision cell.cameras.s") == ["cell.cameras.side."]
    # Hydra's protocol (its own script asks `workbench -sc query=bash`, with `=` kept in the words)
    hydra = subprocess.run([str(VENV_BIN / "workbench"), "-sc", "query=bash"], capture_output=True, text=True,
                           timeout=120, env={**os.environ, "COMP_LINE": "workbench record cell=pre"})
    assert hydra.returncode == 0 and hydra.stdout.split() == ["cell=precision", "cell=precision_fine", "cell=precision_oblique"]
    from workbench.cli.completion import candidates

    # learn / evaluate / report / export: experiment=X is the newest run of X
    assert candidates(["learn"], "experiment=precision_") == ["experiment=precision_align", "experiment=precision_align_fine",
                                                                "experiment=precision_coil"]
    install = _run("record", "--shell-completion", "install=bash")
    assert install.returncode == 0 and "complete -o default -F _workbench workbench" in install.stdout


def test_the_old_folder_names_still_work_with_a_note(tmp_path):
    old = _run("record", f"out_dir={tmp_path / 'rec'}", "--cfg", "job")
    assert old.returncode == 0 and f"recordings_dir: {tmp_path / 'rec'}" in old.stdout
    assert "workbench record: note: out_dir is now recordings_dir" in old.stderr
    report = _run("report", f"out_dir={tmp_path / 'rep'}", "--cfg", "job")
    assert report.returncode == 0 and f"reports_dir: {tmp_path / 'rep'}" in report.stdout
    assert "workbench report: note: out_dir is now reports_dir" in report.stderr


def test_a_config_recorded_with_out_dir_reads_as_recordings_dir():
    from omegaconf import OmegaConf

    from workbench.experiment import structured

    assert structured(OmegaConf.create({"out_dir": "old", "demos": 2})).recordings_dir == "old"


@pytest.mark.slow  # two `workbench report` runs on the session's recorded run (~10-25 s on 2 busy cores)
def test_two_single_run_reports_do_not_overwrite_each_other(recorded_run, tmp_path):
    runs = tmp_path / "recordings" / "pick_insert"
    for name in ("first", "second"):
        shutil.copytree(recorded_run, runs / name)
    for name in ("first", "second"):
        out = _run("report", f"run={runs / name}", f"reports_dir={tmp_path / 'reports'}", "keyframes=0")
        assert out.returncode == 0, out.stderr
        assert str(tmp_path / "reports" / "pick_insert" / name / "index.html") in out.stdout
    pages = {name: (tmp_path / "reports" / "pick_insert" / name / "index.md").read_text() for name in ("first", "second")}
    assert str(runs / "first") in pages["first"] and str(runs / "second") in pages["second"]


def test_an_error_inside_an_app_is_our_line_only(tmp_path):
    out = _run("report", f"run={tmp_path}")  # raised in the report app's task function
    assert _one_error(out, "report").startswith(f"{tmp_path}: not a run directory")
    assert "Error executing job" not in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr


@dataclasses.dataclass
class _Documented:  # a node the comment rules are read from
    plain: int = 1
    dt: float = 0.001  # s; the step
    gap: float = 2.0  # mm above the table, a comment that goes on
    #                   on an indented line below it
    # a comment above two keys: the first gets it
    first: str = "a"  # its own
    second: list[float] = dataclasses.field(default_factory=lambda: [1.0, 2.0])  # mm
    table: dict[str, int] = dataclasses.field(default_factory=lambda: {  # one per entry below
        "a": 1,  # the entry's, not the key's
        "b": 2})


def test_key_comments_are_read_from_the_dataclass_source():
    from workbench.cli.keys import nodes

    (node,) = nodes(_Documented)
    keys = {k.path: k for k in node.keys}
    assert (keys["plain"].default, keys["plain"].unit, keys["plain"].doc) == ("1", "", "")
    assert (keys["dt"].type, keys["dt"].default, keys["dt"].unit, keys["dt"].doc) == ("float", "0.001", "s", "the step")
    assert keys["gap"].unit == "mm" and keys["gap"].doc == "above the table, a comment that goes on on an indented line below it"
    assert keys["first"].doc == "a comment above two keys: the first gets it; its own" and keys["second"].doc == ""
    assert (keys["second"].default, keys["second"].unit) == ("[1.0, 2.0]", "mm")
    assert keys["table"].doc == "one per entry below" and keys["table"].default == "{a: 1, b: 2}"


def test_an_experiments_keys_keep_their_comments_in_the_composed_schema():
    from workbench.cli.keys import keys
    from workbench.experiment import config_schema

    found = {k.path: k for k in keys(config_schema())}  # made by workbench.config.schema / extend
    assert found["learn.n_states"].doc.startswith("HMM states per skill")  # amp_hmm's config.py
    assert found["precision.max_step"].unit == "mm" and found["precision.max_step"].doc == "per teacher step"
    assert found["demos"].doc == "demonstrations per run" and "cell.cameras.NAME.width" in found
