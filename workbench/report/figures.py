"""Report figures as PNG bytes, drawn with matplotlib's Agg canvas (no pyplot, no display)."""

from __future__ import annotations

import io
import math

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

INSERT = "insert"  # the phase drawn highlighted
_SPAN_COLORS = ("#eeeeee", "#dcdcdc")
_INSERT_COLOR = "#ffcf8a"
_FORCE_COLORS = {"fx": "tab:red", "fy": "tab:green", "fz": "tab:blue"}


def png(fig: Figure, dpi: int = 110) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def wrench_figure(table: pd.DataFrame, phases: list[tuple[str, float, float]], title: str) -> bytes:
    """fx, fy, fz (N) against sim time over the demo's phases, shaded and labelled; insert highlighted."""
    fig = Figure(figsize=(11, 3.8), layout="constrained")
    ax = fig.add_subplot()
    for i, (name, t0, t1) in enumerate(phases):
        color = _INSERT_COLOR if name == INSERT else _SPAN_COLORS[i % 2]
        ax.axvspan(t0, t1, color=color, alpha=0.8 if name == INSERT else 1.0, lw=0, zorder=0)
        # labels above the axes, staggered in two rows so short neighbouring phases stay readable
        ax.annotate(name, xy=((t0 + t1) / 2, 1.0), xycoords=("data", "axes fraction"),
                    xytext=(0, 3 + 11 * (i % 2)), textcoords="offset points", ha="center", va="bottom",
                    fontsize=8, fontweight="bold" if name == INSERT else "normal")
    for col, color in _FORCE_COLORS.items():
        ax.plot(table.index, table[col], color=color, lw=1.0, label=col)
    ax.axhline(0, color="black", lw=0.5)
    ax.set_xlim(table.index.min(), table.index.max())
    ax.set_xlabel("sim time [s]")
    ax.set_ylabel("force [N]")
    ax.set_title(title, loc="left", fontsize=10, pad=28)
    ax.legend(loc="lower right", ncols=3, fontsize=8, framealpha=0.9)
    ax.grid(True, lw=0.3, alpha=0.6)
    return png(fig)


def keyframe_figure(frames: list[tuple[float, str, np.ndarray]], title: str, cols: int = 3) -> bytes:
    """A grid of (time, phase, image) frames, each titled with its time and phase."""
    rows = max(1, math.ceil(len(frames) / cols))
    h, w = frames[0][2].shape[:2] if frames else (240, 320)
    fig = Figure(figsize=(3.4 * cols, 3.4 * rows * h / w + 0.5), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    for i, ax in enumerate(fig.subplots(rows, cols, squeeze=False).ravel()):
        ax.set_axis_off()
        if i < len(frames):
            t, phase, image = frames[i]
            ax.imshow(image)
            ax.set_title(f"t = {t:.2f} s · {phase or '-'}", fontsize=9)
    return png(fig)
