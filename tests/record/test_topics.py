"""The topic table as a plug-in point: generic topics plus experiments' tables (entry points of
``workbench.topics``), README's contract and the reader's fallback. Fast: no simulation."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from mcap.writer import Writer

from tests.conftest import ROOT, VENV_BIN, markdown_tables
from workbench.experiments.amp_hmm.topics import AmpInstructionKind
from workbench.experiments.precision.topics import StateKind
from workbench.record.reader import Recording
from workbench.record.recover import recover
from workbench.record.topics import TOPICS, all_topics, extra_topics, json_fallback, markdown_table, plugin_topics, \
    spec_for

README = ROOT / "README.md"


def _readme_topics() -> list[list[str]]:
    section = README.read_text().split("\n## Recordings", 1)[1].split("\n## ", 1)[0]
    table = next(t for t in markdown_tables(section) if t[0][:2] == ["topic", "schema (encoding)"])
    return table[1:]


def test_every_readme_topic_is_in_the_table_with_its_schema():
    specs = {s.pattern: s for s in all_topics()}
    rows = _readme_topics()
    assert len(rows) >= 15
    for topic, schema, *_ in rows:
        pattern = topic.strip("`")
        assert pattern in specs, pattern
        kind = specs[pattern].kind
        assert schema == f"{kind.schema_name} ({kind.encoding})", pattern
    assert {r[0].strip("`") for r in rows} == set(specs)  # and the table has no topic README lacks


def test_generic_table_has_no_experiment_topic_and_plugins_come_from_entry_points():
    generic = {s.pattern for s in TOPICS}
    assert "/teleop/input" in generic and not generic & {"/amp/instruction", "/demo/state"}
    plugins = [s.pattern for s in plugin_topics()]
    assert plugins == ["/amp/instruction", "/demo/attention", "/demo/segment", "/demo/state"]  # amp_hmm, precision
    assert all_topics() == TOPICS + plugin_topics()
    assert isinstance(spec_for("/amp/instruction").kind, AmpInstructionKind)
    assert isinstance(spec_for("/demo/state").kind, StateKind)
    assert all(f"`{s.pattern}`" in markdown_table() for s in all_topics())
    with pytest.raises(KeyError, match="/other/thing"):
        spec_for("/other/thing")


def test_a_fresh_process_loads_the_plugin_tables_itself():
    # the writer is a spawned process: it finds the plug-ins through the entry points, not the parent
    code = ("from workbench.record.topics import spec_for; "
            "print(spec_for('/amp/instruction').kind.schema_name, spec_for('/demo/state').kind.schema_name)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["workbench.AmpInstruction", "workbench.State"]


def _write_foreign(path: Path) -> list[dict]:
    """An MCAP with /events and a JSON topic of an experiment this install does not have."""
    payloads = [{"value": float(i), "nested": {"n": i}, "label": f"s{i}"} for i in range(4)]
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("manifest", {"experiment": "other", "seed": "7", "demo": "0"})
        schema = {"type": "object", "properties": {"value": {"type": "number"}}, "title": "other.Thing"}
        sid = w.register_schema("other.Thing", "jsonschema", json.dumps(schema, sort_keys=True).encode())
        cid = w.register_channel("/other/thing", "json", sid)
        ev = w.register_channel("/events", "json", w.register_schema("workbench.Event", "jsonschema", b"{}"))
        w.add_message(ev, log_time=0, publish_time=0, sequence=0,
                      data=json.dumps({"event": "demo_start", "demo": 0}).encode())
        for i, p in enumerate(payloads):
            t = (i + 1) * 10**8
            w.add_message(cid, log_time=t, publish_time=t, sequence=i + 1, data=json.dumps(p).encode())
        w.finish()
    return payloads


def test_reader_and_recover_fall_back_for_a_json_topic_in_no_table(tmp_path):
    payloads = _write_foreign(tmp_path / "demo_000.mcap")
    with Recording.open(tmp_path / "demo_000.mcap") as rec:
        assert rec.topics["/other/thing"].schema == "other.Thing"
        assert rec.spec("/other/thing").kind.schema_name == "other.Thing"
        assert [m.payload for m in rec.messages("/other/thing")] == payloads
        table = rec.table("/other/thing")
        assert list(table.columns) == ["step", "value", "nested.n"] and list(table["value"]) == [0, 1, 2, 3]
        assert rec.events()["event"].iloc[0] == "demo_start"
    out = recover(tmp_path / "demo_000.mcap")
    assert out.messages == 5 and out.rrd.exists()
    with Recording.open(out.mcap) as rec:
        assert rec.topics["/other/thing"].schema == "other.Thing"
        assert [m.payload for m in rec.messages("/other/thing")] == payloads
    with pytest.raises(KeyError):  # the fallback was scoped to the recovery
        spec_for("/other/thing")


def test_extra_topics_is_scoped():
    spec = json_fallback("/other/thing", "other.Thing")
    with extra_topics([spec]):
        assert spec_for("/other/thing") is spec
        assert spec_for("/tf").kind.schema_name == "foxglove.FrameTransforms"
    with pytest.raises(KeyError):
        spec_for("/other/thing")


def test_workbench_topics_prints_generic_and_plugin_topics():
    out = subprocess.run([str(VENV_BIN / "workbench"), "topics"], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == markdown_table()
    for pattern in ("/wrench/{sensor}/filtered", "/teleop/input", "/amp/instruction", "/demo/state"):
        assert f"| `{pattern}` |" in out.stdout


def test_readme_documents_every_topic():
    readme = README.read_text()
    for spec in all_topics():
        assert f"`{spec.pattern}`" in readme, spec.pattern
