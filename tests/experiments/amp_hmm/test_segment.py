"""Segmentation of recorded AMP demos: real MCAP + .rrd files written by the recording writer,
read back with our reader (segments) and Rerun's (text log, motion series, blueprint)."""

import json

import pytest
import rerun as rr

from workbench.experiments.amp_hmm import parse
from workbench.experiments.amp_hmm.segment import Segment, by_skill, run_segments, segments
from workbench.errors import RecordingError
from workbench.record import Recording
from workbench.record.manifest import build_manifest
from workbench.record.writer import Writer

PART03 = """@part part03
@skill grasp
RobotMove tray_above
ImageProcessing tray_pose
RobotAdjusting
IO manipulator on
@skill -
LightSource upper 0.5
@skill handover
AxisMove 5 -12.5
IO aemm on
IO manipulator off
@point tray_above -260 0 120
"""
GEAR = """@part gear
@skill alignment
LightSource lower 0.4
ImageProcessing pose_error
AdjustWithResult
@skill insert1
ForceControlAxis 6 -4.0 0.5 2.0
"""
# instructions of demo 0 whose ends coincide (IO switches take no time): written in reverse order
SAME_END = (6, 7)  # 0-based indices: `IO aemm on`, `IO manipulator off`


def _executed(script, demo):
    """(end time, payload) of every instruction, one 0.5 s apart except the SAME_END pair;
    the handover's last instruction fails in demo 0."""
    out, t = [], 0.0
    for index, ins in enumerate(script):
        start, t = t, t + (0.0 if demo == 0 and index == SAME_END[1] else 0.5)
        outcome = "failed" if demo == 0 and index == SAME_END[1] else "ok"
        result = {"x_m": 0.001 * index, "score": 0.9} if ins.name == "ImageProcessing" else None
        out.append((t, ins.message(index, script.source, start, t, outcome, result,
                                   "gripper did not open" if outcome != "ok" else "")))
    if demo == 0:
        a, b = SAME_END
        out[a], out[b] = out[b], out[a]
    return out


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """Two demos (part03 with /events, gear without: its demo index comes from the file name)."""
    out = tmp_path_factory.mktemp("amp_run")
    demos = []
    with Writer(queue_size=16) as writer:  # close_files waits for the writer's start
        for demo, text in enumerate((PART03, GEAR)):
            stem = out / f"demo_{demo:03d}"
            script = parse(text, source=f"scripts/demo_{demo:03d}.amp")
            writer.open([dict(type="mcap", path=str(stem.with_suffix(".mcap")), config_yaml="{}\n",
                              manifest=build_manifest("{}\n", 0, demo, "amp_test")),
                         dict(type="rerun", path=str(stem.with_suffix(".rrd")), recording_id=f"amp-{demo}",
                              cameras=[], sensors=[])])
            if demo == 0:
                writer.put("/events", 0, 0, {"event": "demo_start", "demo": demo, "seed": 0})
            for t, payload in _executed(script, demo):
                writer.put("/amp/instruction", int(round(t * 1e9)), int(round(t * 1000)), payload)
            writer.close_files()
            demos.append({"demo": demo, "outcome": "success", "mcap": str(stem.with_suffix(".mcap")),
                          "rrd": str(stem.with_suffix(".rrd"))})
    (out / "run.json").write_text(json.dumps({"experiment": "amp_test", "seed": 0, "demos": demos}))
    return out


def test_segments_follow_the_script_order_and_labels(run_dir):
    with Recording.open(run_dir / "demo_000.mcap") as rec:
        segs = segments(rec)
        # two instructions end together and were written out of order: the reader sees them so
        ends = [m.payload["index"] for m in rec.messages("/amp/instruction")]
        assert ends.index(SAME_END[1]) < ends.index(SAME_END[0])
    mcap = str(run_dir / "demo_000.mcap")
    assert segs == [Segment(0, "part03", "grasp", (1, 9, 12, 5), 0.0, 2.0, mcap, "ok"),
                    # the unlabelled LightSource is left out; the failed IO makes the segment failed
                    Segment(0, "part03", "handover", (3, 7, 5), 2.5, 3.5, mcap, "failed")]
    assert segments(run_dir / "demo_001.mcap") == [
        Segment(1, "gear", "alignment", (8, 9, 10), 0.0, 1.5, str(run_dir / "demo_001.mcap"), "ok"),
        Segment(1, "gear", "insert1", (11,), 1.5, 2.0, str(run_dir / "demo_001.mcap"), "ok")]


def test_run_segments_and_by_skill(run_dir):
    segs = run_segments(run_dir)
    assert [(s.demo, s.skill) for s in segs] == [(0, "grasp"), (0, "handover"), (1, "alignment"), (1, "insert1")]
    groups = by_skill(reversed(segs))
    assert list(groups) == ["grasp", "handover", "alignment", "insert1"]  # SKILLS order
    assert [s.motions for s in groups["alignment"]] == [(8, 9, 10)]
    # without run.json: the demo_*.mcap files in name order
    (run_dir / "run.json").rename(run_dir / "run.json.bak")
    try:
        assert run_segments(run_dir) == segs
    finally:
        (run_dir / "run.json.bak").rename(run_dir / "run.json")


def test_run_segments_errors_name_the_directory(tmp_path):
    with pytest.raises(RecordingError, match=f"{tmp_path}: no run.json and no demo_\\*.mcap"):
        run_segments(tmp_path)
    (tmp_path / "run.json").write_text(json.dumps({"demos": [{"demo": 0, "mcap": None}]}))
    with pytest.raises(RecordingError, match="demo 0 has no mcap"):
        run_segments(tmp_path)


def test_table_has_the_numeric_fields(run_dir):
    with Recording.open(run_dir / "demo_000.mcap") as rec:
        table = rec.table("/amp/instruction")
        assert rec.topics["/amp/instruction"].schema == "workbench.AmpInstruction"
    assert {"step", "index", "line", "motion", "start", "end", "ok", "result.x_m", "result.score"} == set(table)
    assert table["ok"].sum() == len(table) - 1 and table["result.score"].dropna().tolist() == [0.9]


def _cells(chunks, column: str, entity: str | None = None) -> list:
    """Every value of a component column over time (at ``entity``, else anywhere), in logging
    order: the dataframe API keeps one row per time, and two instructions may end together."""
    out = []
    for chunk in chunks:
        batch = chunk.to_record_batch()
        if column in batch.schema.names and not chunk.is_static and entity in (None, chunk.entity_path):
            out += [cell[0] for cell in batch.column(column).to_pylist()]
    return out


def test_rrd_has_the_instruction_log_the_motion_series_and_the_amp_plot(run_dir):
    path = run_dir / "demo_000.rrd"
    reader = rr.chunk.RrdReader(path)
    texts = _cells(reader.stream().to_chunks(), "TextLog:text", "/amp/instruction")
    assert texts[0] == "#0 M1 RobotMove point=tray_above [part03/grasp] ok"
    assert texts[4] == "#4 M8 LightSource light=upper intensity=0.5 [part03] ok"
    assert "#7 M5 IO device=manipulator state=off [part03/handover] failed: gripper did not open" in texts
    with Recording.open(path) as rec:
        motions = [float(m.payload["motion"]) for m in rec.messages("/amp/instruction")]
    assert _cells(reader.stream().to_chunks(), "Scalars:scalars", "/amp/motion") == motions and len(motions) == 8
    df = reader.stream().collect().reader(index="sim_time").to_pandas()
    assert {"/amp/instruction:TextLog:text", "/amp/motion:Scalars:scalars"} <= set(df.columns)
    # the blueprint opened with the file, and the one sent with the first instruction: + AMP plot
    views = sorted(sorted(_cells(reader.stream(store=b).to_chunks(), "ViewBlueprint:display_name"))
                   for b in reader.blueprints())
    assert views == [["AMP motion", "cell", "events"], ["cell", "events"]]
