"""Foxglove-ready recordings: the frames on /tf, the JSON Schemas (in the subset Foxglove's parser
reads, every recorded message valid with `jsonschema`), the shipped layouts and the `mcap`-style
command line tool (pymcap-cli, from the test extra) on a recorded file."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.conftest import ROOT, VENV_BIN
from tests.record.foxglove_checks import foxglove_problems
from workbench.record.foxglove import layout, layout_topics
from workbench.record.reader import Recording
from workbench.record.topics import IOKind, JsonKind, TopicSpec, all_topics, check_json_schemas, json_schema_problems, \
    obj, spec_for

LAYOUTS = ROOT / "conf" / "foxglove"
DEMOS = ("demo_000.mcap", "demo_001.mcap")


@pytest.mark.parametrize("demo", DEMOS)
def test_recording_is_foxglove_ready(recorded_run: Path, demo: str):
    """Every frame /scene, the wrench and the cameras use is on /tf under `world`; every JSON
    message validates against its channel's schema, which declares all its fields."""
    assert foxglove_problems(recorded_run / demo) == []


def test_table_and_sensor_frames_are_on_tf(recorded_run: Path):
    with Recording.open(recorded_run / "demo_000.mcap") as rec:
        frames = {f: pos for f, pos, _ in next(rec.messages("/tf")).payload}
        scene = {e["frame"] for e in next(rec.messages("/scene")).payload}
        wrench = next(rec.messages("/wrench/wrist")).payload
    assert "table" in scene and frames["table"][2] < 0  # the table's centre, under its top at z = 0
    assert wrench["frame"] == "gantry/palm" and wrench["frame"] in frames
    assert scene <= set(frames)


def test_the_schema_checks_name_what_foxglove_cannot_read():
    bad = {"type": "object", "properties": {
        "maybe": {"type": ["number", "null"]}, "pairs": {"type": "array", "items": {"type": "array"}},
        "anything": {"type": "object"}, "ok": {"type": "array", "items": obj({"x": {"type": "number"}})}}}
    problems = json_schema_problems(bad)
    assert [p.split(":")[0] for p in problems] == ["maybe", "pairs", "anything"]
    assert json_schema_problems(obj({"n": {"type": "integer"}})) == []


def test_every_json_topic_schema_is_foxglove_readable():
    io_payload = {"gripper": {"closed": False, "width": 0.01, "holding": ""},
                  "fixture": {"closed": True, "holding": "a"}, "screwdriver": {"on": False},
                  "glue": {"on": False, "volume_nl": 0.0}, "lights": {"key": 1.0}}
    for spec in all_topics():
        if spec.kind.encoding == "json":
            schema = spec.kind.schema_for(io_payload) if isinstance(spec.kind, IOKind) else spec.kind.json_schema
            assert json_schema_problems(schema) == [], spec.pattern
            assert all("description" in s for s in schema["properties"].values()), spec.pattern
    # the experiments' demo_end fields are in the /events schema (Foxglove offers them)
    events = set(spec_for("/events").kind.json_schema["properties"])
    assert {"inserted", "depth_m", "contact_force_n", "aligned_error_um", "failed_instruction"} <= events


def test_a_topic_table_with_a_schema_foxglove_cannot_read_is_refused():
    spec = TopicSpec("/my/thing", JsonKind("my.Thing", obj({"pairs": {"type": "array", "items": {"type": "array"}}})),
                     "-", "-", "-")
    with pytest.raises(ValueError, match=r"topic '/my/thing' \(my.Thing\).*pairs: array items"):
        check_json_schemas([spec])
    check_json_schemas(all_topics())


def test_io_schema_names_an_unknown_device():
    with pytest.raises(ValueError, match=r"device 'pump' has fields \['pressure'\]"):
        IOKind().schema_for({"pump": {"pressure": 1.0}})


def test_shipped_layout_is_the_recordings_and_reads_its_topics(recorded_run: Path):
    with Recording.open(recorded_run / "demo_000.mcap") as rec:
        topics = set(rec.topics)
        made = layout(rec.topics)
    shipped = json.loads((LAYOUTS / "gantry.json").read_text())
    assert shipped == made  # conf/foxglove/gantry.json is what `python -m workbench.record.foxglove` makes
    read = layout_topics(shipped)
    assert read - topics == set()
    assert {"/scene", "/events", "/camera/overview/image", "/camera/closeup/calibration",
            "/wrench/wrist/filtered"} <= read
    kinds = {k.split("!")[0] for k in shipped["configById"]}
    assert {"3D", "Image", "Plot", "RawMessages", "StateTransitions", "Log"} <= kinds


def test_every_shipped_layout_reads_topics_of_the_topic_table():
    """The other cells' layouts (their recordings are checked by the end-to-end tests)."""
    patterns = [s for s in all_topics()]
    for path in sorted(LAYOUTS.glob("*.json")):
        for topic in layout_topics(json.loads(path.read_text())):
            assert any(s.matches(topic) for s in patterns), f"{path.name}: {topic} is in no topic table"


PYMCAP = shutil.which("pymcap-cli", path=str(VENV_BIN)) or shutil.which("pymcap-cli")


@pytest.mark.skipif(PYMCAP is None, reason="pymcap-cli (the test extra) is not installed")
def test_mcap_cli_reads_a_recording(recorded_run: Path, tmp_path: Path):
    """`info` and `doctor` as the Go `mcap` CLI has them, by an independent implementation: every
    topic with its schema and count, the zstd chunks; the structure passes, a cut copy does not."""
    path = recorded_run / "demo_000.mcap"
    with Recording.open(path) as rec:
        topics = rec.topics

    def cli(*args):
        return subprocess.run([PYMCAP, *args], capture_output=True, text=True, timeout=300,
                              env={"COLUMNS": "200", "PATH": str(VENV_BIN)})

    info = cli("info", str(path))
    assert info.returncode == 0, info.stderr
    rows = [[c.strip() for c in line.split("│")] for line in info.stdout.splitlines() if "│" in line]
    listed = {r[2]: (r[3], r[4]) for r in rows if len(r) > 5 and r[2].startswith("/")}
    assert listed == {topic: (t.schema, f"{t.count:,}") for topic, t in topics.items()}
    assert any(r[1] == "zstd" for r in rows if len(r) > 2)
    doctor = cli("doctor", str(path))
    assert doctor.returncode == 0 and "passed MCAP doctor checks" in doctor.stdout, doctor.stdout + doctor.stderr
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    broken = cli("doctor", str(cut))
    assert broken.returncode != 0 and "errors" in broken.stdout
