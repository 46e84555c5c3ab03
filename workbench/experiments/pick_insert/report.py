"""The pick-and-insert report section: every demonstration's insertion force profile in one plot
(the tared axial force over the insertion depth) and a table of where each insertion ended."""

from __future__ import annotations

from typing import Iterable

import numpy as np
from matplotlib.figure import Figure as MplFigure

from workbench.report.document import Block, Figure, Heading, Para, Table
from workbench.report.figures import INSERT, png

SENSOR = "wrist"


def insert_profile(demo) -> tuple[np.ndarray, np.ndarray] | None:
    """(time since the insert phase began [s], filtered fz [N] tared at that moment), or None."""
    span = next(((t0, t1) for name, t0, t1 in demo.phases if name == INSERT), None)
    topic = f"/wrench/{SENSOR}/filtered"
    if span is None or topic not in demo.recording.topics:
        return None
    fz = demo.recording.table(topic)["fz"]
    fz = fz[(fz.index >= span[0]) & (fz.index <= span[1])]
    if fz.empty:
        return None
    return fz.index.to_numpy() - span[0], fz.to_numpy() - fz.iloc[0]


def profiles_figure(profiles: dict[str, tuple[np.ndarray, np.ndarray]]) -> bytes:
    fig = MplFigure(figsize=(8, 3.4), layout="constrained")
    ax = fig.add_subplot()
    for stem, (t, fz) in profiles.items():
        ax.plot(t, fz, lw=1.0, label=stem)
    ax.set_xlabel("time since the insertion began [s]")
    ax.set_ylabel("tared fz [N]")
    ax.grid(True, lw=0.3, alpha=0.6)
    ax.legend(fontsize=8, ncols=4)
    return png(fig)


def insertion_section(run) -> Iterable[Block]:
    profiles = {d.stem: p for d in run.demos if (p := insert_profile(d)) is not None}
    if not profiles:
        return
    yield Heading("Insertion force profiles")
    yield Figure("insertion_profiles.png", profiles_figure(profiles),
                 f"Filtered axial force at `{SENSOR}` during the insert phase of every demonstration, "
                 "tared when the phase began: the rise is the contact that ends the insertion.")
    yield Table(["demo", "insert phase [s]", "peak tared fz [N]"],
                [[stem, f"{t[-1]:.2f}", f"{np.max(np.abs(fz)):.2f}"] for stem, (t, fz) in profiles.items()])
    yield Para("The teacher stops pushing at `demo.insert_force`; the peak can overshoot it by the servo's lag.")
