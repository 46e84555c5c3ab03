"""Figures of the skill-learning report: BLEU bars (Fig. 9 style) and HMM matrices (Table 2 style)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from workbench.experiments.amp_hmm import MOTION_NAMES
from workbench.report.figures import png

METHOD_COLORS = {"hmm": "tab:blue", "viterbi": "tab:cyan", "gmr": "tab:orange", "lwr": "tab:green"}


def bleu_bars(table: dict[str, dict[str, float]], title: str, reference: float | None = 0.9) -> bytes:
    """Grouped bars: BLEU per skill (groups) and method (bars); a dashed line at the paper's 0.9."""
    skills = list(table)
    methods = [m for m in METHOD_COLORS if any(m in row for row in table.values())]
    fig = Figure(figsize=(max(5.0, 1.6 * len(skills) + 2), 3.6), layout="constrained")
    ax = fig.add_subplot()
    width = 0.8 / max(1, len(methods))
    for k, method in enumerate(methods):
        x = np.arange(len(skills)) + (k - (len(methods) - 1) / 2) * width
        ax.bar(x, [table[s].get(method, np.nan) for s in skills], width, label=method, color=METHOD_COLORS[method])
    if reference is not None:
        ax.axhline(reference, color="black", ls="--", lw=0.8, label=f"paper: HMM close to {reference}")
    ax.set_xticks(np.arange(len(skills)), skills)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("BLEU")
    ax.set_title(title, loc="left", fontsize=10)
    ax.legend(fontsize=8, ncols=len(methods) + 1, loc="upper center", bbox_to_anchor=(0.5, -0.12), frameon=False)
    ax.grid(True, axis="y", lw=0.3, alpha=0.6)
    return png(fig)


def symbol_label(motion: int) -> str:
    return f"{motion} {MOTION_NAMES.get(motion, '?')}"


def _heatmap(ax, matrix, rows: list[str], cols: list[str], title: str) -> None:
    matrix = np.asarray(matrix, float)
    ax.imshow(matrix, cmap="Blues", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(np.arange(len(cols)), cols, rotation=60, ha="right", fontsize=7)
    ax.set_yticks(np.arange(len(rows)), rows, fontsize=7)
    ax.set_title(title, loc="left", fontsize=9)
    for (i, j), v in np.ndenumerate(matrix):
        if v >= 0.005:
            ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=5.5, color="white" if v > 0.6 else "black")


def used_symbols(emission, threshold: float = 1e-6) -> list[int]:
    """Motion numbers (1-based) that some state emits: B's columns shown, as Table 2 does."""
    return [k + 1 for k in np.flatnonzero(np.asarray(emission).max(axis=0) > threshold)]


def hmm_panels(panels: list[tuple[str, np.ndarray, list[int] | None]], title: str, cols: int = 2) -> bytes:
    """Matrices in a grid of ``cols`` columns: (title, matrix, B's motion numbers or None for A) per panel."""
    rows = -(-len(panels) // cols)
    fig = Figure(figsize=(4.8 * cols, 4.4 * rows), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    for ax, (name, matrix, symbols) in zip(fig.subplots(rows, cols, squeeze=False).ravel(), panels):
        states = [str(i + 1) for i in range(np.shape(matrix)[0])]
        cols = [symbol_label(m) for m in symbols] if symbols is not None else states
        _heatmap(ax, matrix, states, cols, name)
        ax.set_ylabel("state", fontsize=8)
        ax.set_xlabel("motion" if symbols is not None else "next state", fontsize=8)
    return png(fig)
