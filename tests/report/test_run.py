"""A run's recordings, opened for the report (Run): the phases of a demonstration."""

from __future__ import annotations

from workbench.report import Run


def test_phases_tile_the_demo(recorded_run):
    with Run(recorded_run) as run:
        phases, events = run.demos[0].phases, run.demos[0].events
    assert "insert" in [name for name, _, _ in phases]
    assert all(a[2] == b[1] for a, b in zip(phases, phases[1:]))  # contiguous spans
    assert phases[-1][2] == next(e["time"] for e in events if e["event"] == "demo_end")
