"""The Rerun sink's blueprint, built from the topic table: the views of before for the generic topics
and each experiment's, and the AMP plot gained with the first instruction. Fast: no simulation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import rerun as rr
import rerun.blueprint as rrb

from workbench.experiments.amp_hmm.topics import AMP_MOTION
from workbench.record.rerun_sink import RerunSink, blueprint


def _views(container):
    for x in container.contents:
        if isinstance(x, rrb.View):
            yield type(x).__name__, x.name, str(x.origin), x.contents
        elif isinstance(x, rrb.Container):
            yield from _views(x)


def _as_sets(views):
    return {(t, n, o, frozenset(c) if isinstance(c, list) else c) for t, n, o, c in views}


# the default blueprint as it was when the Rerun sink named the topics itself (and /command since)
_SCENE = ("Spatial3DView", "cell", "/", frozenset(
    ["+ /**"] + [f"- {p}" for p in ("/wrench/**", "/joint_states/**", "/command/**", "/io/**", "/events/**", "/log/**",
                                     "/amp/**", "/demo/**", "/teleop/**")]))


_EVENTS = ("TextLogView", "events", "/", frozenset(["/events", "/log", "/amp/instruction", "/demo/attention",
                                                    "/demo/segment", "/teleop/input"]))


_BASE = {_SCENE, _EVENTS, ("Spatial2DView", "overview", "/camera/overview/image", "$origin/**"),
         ("TimeSeriesView", "wrist force (N)", "/wrench/wrist",
          frozenset(["/wrench/wrist/force", "/wrench/wrist/filtered/force"]))}


@pytest.mark.parametrize("topics, extra", [
    ((), set()),
    (("/events", "/tf", "/wrench/wrist"), set()),
    (("/events", "/amp/instruction"), {("TimeSeriesView", "AMP motion", AMP_MOTION, "$origin/**")}),
    (("/demo/attention", "/demo/segment", "/demo/state"), {("TimeSeriesView", "state", "/demo", "$origin/**")}),
])
def test_blueprint_views_are_those_of_before(topics, extra):
    views = list(_views(blueprint(["overview"], ["wrist"], topics).root_container))
    assert _as_sets(views) == _BASE | extra
    assert len(views) == len(_BASE | extra)


def _instruction(index: int) -> dict:
    return {"index": index, "line": index + 1, "source": "x.amp", "motion": 1 + index, "name": "RobotMove",
            "args": {"point": "p"}, "start": float(index), "end": index + 0.5, "outcome": "ok", "skill": "",
            "part": "", "result": {}, "error": ""}


def _blueprint_view_names(path: Path) -> list[list[str]]:
    reader = rr.chunk.RrdReader(path)
    out = []
    for store in reader.blueprints():
        names = []
        for chunk in reader.stream(store=store).to_chunks():
            batch = chunk.to_record_batch()
            if "ViewBlueprint:display_name" in batch.schema.names:
                names += [c[0] for c in batch.column("ViewBlueprint:display_name").to_pylist()]
        out.append(sorted(names))
    return sorted(out)


def test_rerun_sink_gains_the_amp_plot_with_the_first_instruction(tmp_path):
    sink = RerunSink(tmp_path / "demo.rrd", "test-amp", [], [])
    sink.write("/events", 0, 0, {"event": "demo_start", "demo": 0})
    for i in range(3):
        sink.write("/amp/instruction", (i + 1) * 10**9, i + 1, _instruction(i))
    sink.close()
    assert _blueprint_view_names(tmp_path / "demo.rrd") == [["AMP motion", "cell", "events"], ["cell", "events"]]


def _wrench(i: int) -> dict:
    return {"fx": 0.1 * i, "fy": -0.1 * i, "fz": 1.0, "tx": 0.0, "ty": 0.0, "tz": 0.01 * i, "frame": "wrist"}


def test_scalars_and_transforms_go_in_columns_with_every_row_at_its_time(tmp_path):
    sink = RerunSink(tmp_path / "demo.rrd", "test-columns", [], ["wrist"])
    sink.log.MAX_ROWS = 400  # a flush midway, as a longer recording has (on the row count, not the clock)
    n = 300
    for i in range(n):
        t_ns = i * 2_000_000  # 2 ms steps
        sink.write("/wrench/wrist", t_ns, i, _wrench(i))
        if i % 5 == 0:
            sink.write("/tf", t_ns, i, [("peg", (0.001 * i, 0.0, 0.1), (0.0, 0.0, 0.0, 1.0))])
        if i % 100 == 0:
            sink.write("/events", t_ns, i, {"event": "mark", "i": i})
    sink.close()
    reader = rr.chunk.RrdReader(tmp_path / "demo.rrd")
    df = reader.stream().collect().reader(index="step").to_pandas()
    force = df[["step", "sim_time", "/wrench/wrist/force:Scalars:scalars"]].dropna()
    assert force["step"].tolist() == list(range(n))
    assert np.allclose([v.total_seconds() for v in force["sim_time"]], np.arange(n) * 0.002)
    assert np.allclose(np.stack(force.iloc[-1, 2]).ravel(), [0.1 * (n - 1), -0.1 * (n - 1), 1.0])
    peg = df[["step", "/peg:Transform3D:translation"]].dropna()
    assert peg["step"].tolist() == list(range(0, n, 5))
    assert np.allclose(np.stack(peg.iloc[-1, 1]).ravel(), [0.001 * (n - 5), 0.0, 0.1], atol=1e-7)
    assert df[["step", "/events:TextLog:text"]].dropna()["step"].tolist() == [0, 100, 200]
    # one chunk per entity and flush, not one per sample (`rerun rrd stats` would ask to optimize)
    per_entity: dict[str, int] = {}
    for chunk in reader.stream().to_chunks():
        per_entity[chunk.entity_path] = per_entity.get(chunk.entity_path, 0) + 1
    assert per_entity["/wrench/wrist/force"] <= 3 and per_entity["/peg"] <= 3, per_entity
