"""Figures of the seed 001 report: the pose alignment's demonstrations and SEDS rollouts in the
two image views (Fig. 8a, b), its coupled directional inference (Fig. 8c), an execution's images
with trajectories drawn on them (Fig. 9a, b) and its tracking of the references (Fig. 9c, d)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from workbench.report.figures import png

VIEW_LABELS = (("side", "{RI1}", "u1", "v1"), ("mid", "{RI2}", "u2", "v2"))
TARGET_COLOR = "magenta"


def _view_axes(fig: Figure):
    axes = fig.subplots(1, 2, squeeze=True)
    for ax, (view, frame, u, v) in zip(axes, VIEW_LABELS):
        ax.set_title(f"{view} view, object 1 in {frame} (on object 2)", loc="left", fontsize=9)
        ax.set_xlabel(f"{u} [px]")
        ax.set_ylabel(f"{v} [px]")
        ax.grid(True, lw=0.3, alpha=0.6)
        ax.set_aspect("equal", adjustable="datalim")
    return axes


def view_trajectories(demos: list[np.ndarray], rollouts: list[np.ndarray], target: np.ndarray, title: str,
                      labels: list[str] | None = None, demo_label: str = "demonstration",
                      rollout_label: str = "SEDS rollout", ok: list[bool] | None = None) -> bytes:
    """Object 1's position [u1, v1, u2, v2] in the frames on object 2: one panel per view.
    ``demos`` (solid, numbered at their start by ``labels``) and ``rollouts`` (dashed; red where
    ``ok`` is False) are (T, 4) arrays; ``target`` (4,) is marked in magenta."""
    fig = Figure(figsize=(11, 4.6), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    axes = _view_axes(fig)
    colors = [f"C{i % 10}" for i in range(max(len(demos), len(rollouts)))]
    for i, ax in enumerate(axes):
        c = slice(2 * i, 2 * i + 2)
        for n, traj in enumerate(demos):
            ax.plot(traj[:, c][:, 0], traj[:, c][:, 1], "-", color=colors[n], lw=1.0, alpha=0.8,
                    label=demo_label if n == 0 else None)
            ax.plot(*traj[0, c], "o", color=colors[n], ms=3)
            if labels:
                ax.annotate(labels[n], traj[0, c], xytext=(3, 3), textcoords="offset points", fontsize=7,
                            color=colors[n])
        for n, traj in enumerate(rollouts):
            bad = ok is not None and not ok[n]
            color = "tab:red" if bad else ("black" if demos else "tab:blue")
            ax.plot(traj[:, c][:, 0], traj[:, c][:, 1], "--", color=color, lw=0.9, alpha=0.9 if demos else 0.6,
                    label=rollout_label if n == 0 else None)
            if not demos:
                ax.plot(*traj[0, c], "o", color=color, ms=3)
        ax.plot(*target[c], "*", color=TARGET_COLOR, ms=12, mec="black", mew=0.5, label="target ξ*", zorder=5)
    axes[0].legend(fontsize=8, loc="best")
    return png(fig)


def coupled_inference(progress: list[np.ndarray], phi: list[np.ndarray], grid: np.ndarray, mean: np.ndarray,
                      lower: np.ndarray, upper: np.ndarray, title: str) -> bytes:
    """The demonstrations' [φ1, φ2] against ||ξ - ξ*|| as points, the GMR mean (blue) and its 3σ
    band (cyan, dashed) over ``grid``; one panel per component."""
    fig = Figure(figsize=(11, 3.8), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    for i, ax in enumerate(fig.subplots(1, 2, squeeze=True)):
        for n, (p, y) in enumerate(zip(progress, phi)):
            ax.plot(p, y[:, i], ".", color="0.45", ms=3, label="demonstrations" if n == 0 else None)
        ax.plot(grid, mean[:, i], color="tab:blue", lw=1.5, label="GMR E[φ | ||ξ - ξ*||]")
        ax.plot(grid, lower[:, i], "--", color="c", lw=1.0, label="3σ band")
        ax.plot(grid, upper[:, i], "--", color="c", lw=1.0)
        ax.axhline(90.0, color="black", lw=0.5, ls=":")
        ax.set_xlabel("||ξ - ξ*|| [px]")
        ax.set_ylabel(f"φ{i + 1} [deg]")
        ax.set_title(f"object 2's direction in {VIEW_LABELS[i][1]} on object 1 ({VIEW_LABELS[i][0]} view)",
                     loc="left", fontsize=9)
        ax.grid(True, lw=0.3, alpha=0.6)
    fig.axes[0].legend(fontsize=8, loc="best")
    return png(fig)


def image_pair(images: list[tuple[str, np.ndarray]], title: str,
               crop: tuple[int, int, int, int] | None = None) -> bytes:
    """(title, RGB image) per panel side by side; ``crop`` (x0, y0, x1, y1) px shows a zoom only."""
    fig = Figure(figsize=(5.2 * len(images), 4.4), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    for ax, (name, image) in zip(np.atleast_1d(fig.subplots(1, len(images), squeeze=False).ravel()), images):
        ax.imshow(image, interpolation="nearest")
        if crop is not None:
            x0, y0, x1, y1 = crop
            ax.set_xlim(x0, x1)
            ax.set_ylim(y1, y0)
        ax.set_title(name, fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    return png(fig)


def tracking(panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]], title: str,
             perturb: int | None = None, cols: int = 2) -> bytes:
    """Per panel (y label, steps, measured, reference steps, reference): what the vision measured
    (solid) and the reference the action sent one step earlier (dashed) over the time steps; the
    perturbation step marked where it falls within them."""
    rows = -(-len(panels) // cols)
    fig = Figure(figsize=(5.6 * cols, 3.2 * rows + 0.4), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, (label, t, measured, t_ref, reference) in zip(axes, panels):
        ax.plot(t, measured, "-o", color="tab:blue", ms=3, lw=1.2, label="measured")
        ax.plot(t_ref, reference, "--s", color="tab:orange", ms=3, lw=1.0, label="reference (sent at t - 1)")
        if perturb is not None and 0 <= perturb <= max(t):
            ax.axvline(perturb, color="tab:red", lw=0.8, ls=":", label=f"object 2 lifted (t = {perturb})")
        ax.set_xlabel("time step t")
        ax.set_ylabel(label, fontsize=9)
        ax.grid(True, lw=0.3, alpha=0.6)
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    axes[0].legend(fontsize=8, loc="best")
    return png(fig)
