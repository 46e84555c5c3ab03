"""Seed 000 end to end at a small size, through the real command line: record AMP demonstrations
of two parts that between them show the gear's four skills, learn, evaluate (with one closed-loop
run that must insert the gear), report; and `workbench run-script`."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT, VENV_BIN, background_run, workbench
from tests.record.foxglove_checks import foxglove_problems
from workbench.experiments.amp_hmm import parse_file
from workbench.experiments.amp_hmm.segment import run_segments
from workbench.record import Recording
from workbench.record.foxglove import layout_topics

pytestmark = pytest.mark.slow

WORKBENCH = str(VENV_BIN / "workbench")


@background_run
def amp_work(work: Path) -> Path:
    """Parts 4 (grasp, handover, insert2) and 11 (grasp, alignment, insert1), seed 3, recorded (MCAP
    only) into rec/, then learned, evaluated (with one closed-loop run of the gear: grasp, handover,
    alignment, insert2, never demonstrated as a whole) and reported into reports/."""
    out = workbench("record", "experiment=amp_hmm", "demos=2", "amp.order=[part04,part11]", "seed=3",
                    "record.rerun=false", "recordings_dir=rec", cwd=work)
    (work / "record.stdout").write_text(out)
    (run,) = list((work / "rec" / "amp_hmm").iterdir())
    workbench("learn", f"run={run}", cwd=work)
    workbench("evaluate", f"run={run}", "evaluate.closed_loop_seeds=1", cwd=work)
    workbench("report", f"run={run}", "reports_dir=reports", cwd=work)
    return work


@pytest.fixture(scope="module")
def amp_run(amp_work) -> Path:
    (run,) = list((amp_work / "rec" / "amp_hmm").iterdir())
    return run


def test_demonstrations_are_recorded_with_their_scripts(amp_run):
    summary = json.loads((amp_run / "run.json").read_text())
    assert [d["part"] for d in summary["demos"]] == ["part04", "part11"]
    assert all(d["outcome"] == "success" and d["completed"] for d in summary["demos"]), summary
    for d in summary["demos"]:
        assert d["depth_m"] > 0.9 * 12e-3 and d["lateral_error_m"] < 0.3e-3
    # the learners' data come from the recording, and they are exactly what the scripts said
    segments = run_segments(amp_run)
    skills = {"part04": ("grasp", "handover", "insert2"), "part11": ("grasp", "alignment", "insert1")}
    assert [(s.part, s.skill) for s in segments] == [(p, k) for p, ks in skills.items() for k in ks]
    for demo, part in enumerate(skills):
        script = parse_file(amp_run / "scripts" / f"demo_{demo:03d}.amp")
        for skill in skills[part]:
            recorded = next(s for s in segments if s.part == part and s.skill == skill)
            assert list(recorded.motions) == [i.motion for i in script if i.skill == skill]
    with Recording.open(amp_run / "demo_000.mcap") as rec:
        assert {"/amp/instruction", "/camera/tray/image", "/camera/cam_upper/image", "/wrench/mam"} <= set(rec.topics)


def test_the_recordings_are_foxglove_ready(amp_run):
    """The demonstrations and the closed-loop run: frames on /tf, every JSON message valid against
    its recorded schema (AMP's demo_end fields, /amp/instruction's args and results included); the
    shipped modular-cell layout reads only topics a demonstration has."""
    closed_loop = json.loads((amp_run / "evaluation.json").read_text())["closed_loop"]["runs"][0]["mcap"]
    for path in sorted(amp_run.glob("demo_*.mcap")) + [Path(closed_loop)]:
        assert foxglove_problems(path) == [], path
    with Recording.open(amp_run / "demo_000.mcap") as rec:
        assert layout_topics(json.loads((ROOT / "conf" / "foxglove" / "modular.json").read_text())) <= set(rec.topics)


def test_a_recording_without_rerun_names_only_the_mcap(amp_work):
    out = (amp_work / "record.stdout").read_text()
    assert "open: Foxglove, or any MCAP tool" in out and "rerun None" not in out and ".rrd" not in out


def test_learn_evaluate_report(amp_work, amp_run):
    skills = {"grasp", "handover", "alignment", "insert1", "insert2"}
    for skill in skills:
        for method in ("hmm", "gmr", "lwr"):
            assert json.loads((amp_run / "models" / skill / f"{method}.json").read_text())["format"]
    evaluation = json.loads((amp_run / "evaluation.json").read_text())
    for key in ("table", "adaptive"):
        table = evaluation["bleu"][key]
        assert set(table) == skills and all(set(row) == {"hmm", "viterbi", "gmr", "lwr"} for row in table.values())
        assert all(0.0 <= v <= 1.0 for row in table.values() for v in row.values())
    loop = evaluation["closed_loop"]
    assert loop["part"] == "gear" and len(loop["runs"]) == 1 and set(loop["binding"]) == set(loop["skills"])
    run = loop["runs"][0]
    with Recording.open(run["mcap"]) as rec:  # the closed-loop run is a recording like any other
        executed = [m.payload["motion"] for m in rec.messages("/amp/instruction")]
    assert executed == parse_file(loop["script"]).motions[: len(executed)]
    for skill, b in loop["binding"].items():  # every generated motion is bound or listed as dropped
        assert len(b["bound"]) + len(b["dropped"]) == len(b["generated"]) == len(loop["generated"][skill])
    # the learned skills, bound to the taught parameters (and fine-tuned when binding left a taught
    # instruction out), assemble the gear: seeded tray pose and placement, never demonstrated as a whole
    left_out = any(b["left_out"] for b in loop["binding"].values())
    assert ("finetuned" in loop) == left_out
    final = loop["finetuned"]["runs"][0] if left_out else run
    assert final["success"] and final["outcome"] == "success" and final["depth_mm"] > 0.9 * 16.0, final
    (run,) = list((amp_work / "rec" / "amp_hmm").iterdir())
    page = (amp_work / "reports" / "amp_hmm" / run.name / "index.md").read_text()
    for text in ("BLEU", "Leave one part out", "Closed loop", "sacrebleu"):
        assert text.lower() in page.lower(), text


@background_run
def script_work(work: Path) -> Path:
    workbench("run-script", str(ROOT / "examples" / "modular_peg.amp"), "cell=modular", "recordings_dir=rec", cwd=work)
    return work


def test_run_script_executes_a_script_file(script_work):
    (run,) = list((script_work / "rec" / "run_script").iterdir())
    (demo,) = json.loads((run / "run.json").read_text())["demos"]
    assert demo["outcome"] == "success" and demo["completed"], demo
    with Recording.open(demo["mcap"]) as rec:
        motions = [m.payload["motion"] for m in rec.messages("/amp/instruction")]
    assert motions == parse_file(ROOT / "examples" / "modular_peg.amp").motions


def test_a_malformed_script_is_refused_before_anything_runs(tmp_path):
    bad = tmp_path / "bad.amp"
    bad.write_text("RobotMove home\nAxisMove 9 1.0\nIO gripper on\n")
    out = subprocess.run([WORKBENCH, "run-script", str(bad), "cell=modular", "recordings_dir=rec"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode != 0
    assert f"{bad}:2:10: expected axis: an axis number" in out.stderr
    assert f"{bad}:3:4: expected device: one of" in out.stderr


@background_run
def sweep_work(work: Path) -> Path:
    """`record --multirun` over seeds 0, 1 and learn.n_states 0, 3 (one demo of part 10 each: the
    box, a third of part 9's simulation time; MCAP only) into rec/, then learn, evaluate (no closed
    loop) and report over the sweep (no keyframes) into reports/."""
    workbench("record", "--multirun", "experiment=amp_hmm", "demos=1", "amp.order=[part10]", "seed=0,1",
              "learn.n_states=0,3", "record.rerun=false", "recordings_dir=rec", cwd=work)
    (sweep,) = list((work / "rec" / "amp_hmm").iterdir())
    workbench("learn", f"run={sweep}", cwd=work)
    workbench("evaluate", f"run={sweep}", "evaluate.closed_loop_seeds=0", cwd=work)
    workbench("report", f"run={sweep}", "reports_dir=reports", "keyframes=0", cwd=work)
    return work


def test_a_sweep_over_seeds_and_states_aggregates_into_one_table(sweep_work):
    (sweep,) = list((sweep_work / "rec" / "amp_hmm").iterdir())
    for job in sorted(p for p in sweep.iterdir() if (p / "run.json").is_file()):
        grasp = json.loads((job / "models" / "skills.json").read_text())["skills"]["grasp"]
        recorded = (job / ".hydra" / "overrides.yaml").read_text()
        # n_states=0: one state per step of the median demonstration
        assert grasp["n_states"] == (3 if "learn.n_states=3" in recorded else grasp["length"]), (job, grasp)
    # reproducible: the two jobs of seed 0 recorded the same demonstration, seed 1 another one
    jobs = {tuple(sorted((job / ".hydra" / "overrides.yaml").read_text().split())): job
            for job in sweep.iterdir() if (job / "run.json").is_file()}

    def executed(seed: int, states: int) -> list[dict]:
        job = next(j for key, j in jobs.items() if f"seed={seed}" in key and f"learn.n_states={states}" in key)
        with Recording.open(job / "demo_000.mcap") as rec:
            return [{k: v for k, v in m.payload.items() if k != "source"} for m in rec.messages("/amp/instruction")]

    assert executed(0, 0) == executed(0, 3) != executed(1, 0)
    page = (sweep_work / "reports" / "amp_hmm" / sweep.name / "index.md").read_text()
    table = page[page.index("BLEU over seeds"):]
    for setting in ("`learn.n_states=0`", "`learn.n_states=3`"):
        row = next(line for line in table.splitlines() if line.startswith(f"| {setting} | grasp |"))
        assert row.count("±") >= 4 and "| 2 |" in row, row  # 2 seeds per setting, mean ± std per method
