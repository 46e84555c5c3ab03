"""Seed 001 end to end through the real command line: demonstrations by Algorithm 1 recorded,
segmented from the recordings, learned (SEDS + coupled GMR per stage) and executed by Algorithm 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, background_run, workbench
from tests.record.foxglove_checks import foxglove_problems
from workbench.experiments.precision.action_models import load_skill
from workbench.experiments.precision.segments import by_stage, run_segments
from workbench.record.foxglove import layout_topics
from workbench.record.reader import Recording

pytestmark = pytest.mark.slow

SKILL_CLASSES = ["image_feature_guided", "force_constrained", "grip", "force_constrained", "glue",
                 "image_feature_guided", "force_constrained", "glue", "force_constrained"]


@background_run
def run(work: Path) -> Path:
    """One full sleeve-cavity demonstration and three pose alignments, seed 0, recorded (MCAP only);
    the skill learned from them and its pose alignment executed once."""
    workbench("record", "experiment=precision_align", "demos=4", "precision.full_demos=1", "record.rerun=false",
              "recordings_dir=rec", cwd=work)
    (run_dir,) = (work / "rec" / "precision_align").iterdir()
    workbench("learn", f"run={run_dir}", cwd=run_dir)
    workbench("evaluate", f"run={run_dir}", "evaluate.executions=1", "evaluate.stages=1", cwd=run_dir)
    return run_dir


def test_segmentation_of_the_recordings_yields_the_skill(run):
    demos = run_segments(run)
    assert [[s.action_class for s in segs] for segs in demos] == [SKILL_CLASSES] + [SKILL_CLASSES[:1]] * 3
    full = demos[0]
    assert [s.controllers for s in full[:3]] == [("m1", "m3"), ("m1",), ("gripper1",)]
    align = full[0]
    assert set(align.states) == {"Ip1", "Id1", "Ip2", "Id2"} and align.states["Ip1"].shape[1] == 4
    assert align.steps > 5 and align.objects == {"1": "sleeve", "2": "cavity"}
    assert set(full[1].states) == {"m", "f"} and full[5].objects == {"1": "needle", "2": "sleeve"}
    assert full[7].states["glue"][-1, 0] >= 10.0  # nl at the joint
    assert set(align.cameras) >= {"side", "mid"} and align.cameras["side"].shape == (3, 4)
    stages = by_stage(demos)
    assert [len(s) for s in stages] == [4] + [1] * 8


def test_learn_and_execute_the_pose_alignment(run):
    actions = load_skill(run / "models" / "skill")
    assert [a.action_class for a in actions] == SKILL_CLASSES
    align = actions[0]
    assert align.ds.is_stable() and len(align.target) == 3 and len(align.params["demos"]) == 4
    phi0 = align.coupled.predict(np.array([0.0]))[0]
    assert np.all(np.abs(phi0 - 90.0) < 1.5)  # aligned objects are parallel
    ev = json.loads((run / "evaluation.json").read_text())
    (execution,) = ev["executions"]
    (action,) = execution["actions"]
    assert action["ok"], action
    assert action["steps"] > ev["settings"]["perturb_step"]  # object 2 was lifted during the action
    assert np.abs(action["error_px"]).max() < 3.0  # ξ ended at the learned target
    table = ev["table1"]["table"]
    for view in ("side", "mid"):
        assert 0 < table[view]["position_px"]["rms"]["mean"] < 5
        assert 0 <= table[view]["direction_deg"]["rms"]["mean"] < 2


def test_the_recordings_are_foxglove_ready(run):
    """The full demonstration (every stage's demo_end fields), the pose alignments and the execution
    (its actions): frames on /tf, every JSON message valid against its recorded schema; the shipped
    precision-cell layout reads only topics a demonstration has."""
    (execution,) = json.loads((run / "evaluation.json").read_text())["executions"]
    for path in sorted(run.glob("demo_*.mcap")) + [Path(execution["mcap"])]:
        assert foxglove_problems(path) == [], path
    with Recording.open(run / "demo_000.mcap") as rec:
        assert layout_topics(json.loads((ROOT / "conf" / "foxglove" / "precision.json").read_text())) <= set(rec.topics)
