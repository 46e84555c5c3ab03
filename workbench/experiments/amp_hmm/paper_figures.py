"""Seed 000's figures drawn from our data: Fig. 7 (the demonstrations' motion numbers, segmented by
skill), Fig. 8 (GMR and LWR regression curves over the step index against the demonstrations),
Fig. 10 (module trajectories of one closed-loop run) and Fig. 11 (keyframes of the gear assembly
from the recorded cameras)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.segment import Segment
from workbench.record.reader import Recording
from workbench.report.figures import keyframe_figure, png
from workbench.report.run import Demo

SKILL_COLORS = dict(zip(SKILLS, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))
# Fig. 10's modules: (title, joints of /joint_states, unit scale, unit)
MODULES = (("MJRM (1-5)", ("mjrm/x", "mjrm/z"), 1e3, "mm"), ("MJRM rotations", ("mjrm/r1", "mjrm/r2", "mjrm/r3"),
                                                               180 / math.pi, "deg"),
           ("MAM (6-8)", ("mam/x", "mam/y"), 1e3, "mm"), ("MAM rotation", ("mam/rz",), 180 / math.pi, "deg"),
           ("AEMM (9-10)", ("aemm/z",), 1e3, "mm"), ("CAM (11-12)", ("cam/y", "cam/x"), 1e3, "mm"))


def motion_data(segments: list[Segment], cols: int = 3) -> bytes:
    """Fig. 7: per demonstration (one panel each, titled by part) its motion numbers over the step
    index, coloured by skill segment."""
    demos: dict[int, list[Segment]] = {}
    for s in segments:
        demos.setdefault(s.demo, []).append(s)
    rows = max(1, math.ceil(len(demos) / cols))
    fig = Figure(figsize=(4.2 * cols, 2.1 * rows + 0.6), layout="constrained")
    fig.suptitle("Motion numbers of every demonstration, segmented by skill (cf. the paper's Fig. 7)",
                 fontsize=10, x=0.01, ha="left")
    axes = fig.subplots(rows, cols, squeeze=False).ravel()
    for ax, (demo, segs) in zip(axes, demos.items()):
        step = 0
        for s in segs:
            x = np.arange(step, step + len(s.motions))
            ax.step(x, s.motions, where="mid", color=SKILL_COLORS.get(s.skill, "gray"), lw=1.4, label=s.skill)
            ax.plot(x, s.motions, ".", color=SKILL_COLORS.get(s.skill, "gray"), ms=3)
            step += len(s.motions)
        ax.set_title(f"{segs[0].part} (demo {demo})", fontsize=8, loc="left")
        ax.set_ylim(0, 13)
        ax.set_yticks([1, 3, 5, 7, 9, 11])
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3, alpha=0.5)
    for ax in axes[len(demos):]:
        ax.set_axis_off()
    handles = [ax.plot([], [], color=c, lw=2)[0] for c in SKILL_COLORS.values()]
    fig.legend(handles, list(SKILL_COLORS), loc="outside lower center", ncols=len(SKILLS), fontsize=8, frameon=False)
    return png(fig)


def regression_curves(models: dict[str, dict], sequences: dict[str, list], lengths: dict[str, int]) -> bytes:
    """Fig. 8: per skill (columns) the LWR (top row) and GMR (bottom row) regression of the motion
    number on the step index (line) over the demonstrations (dots)."""
    skills = [s for s in SKILLS if s in models and s in sequences]
    fig = Figure(figsize=(3.0 * max(1, len(skills)), 5.2), layout="constrained")
    fig.suptitle("LWR (a-e) and GMR (f-j) regression curves against the demonstrations (cf. the paper's Fig. 8)",
                 fontsize=10, x=0.01, ha="left")
    axes = fig.subplots(2, max(1, len(skills)), squeeze=False)
    rng = np.random.default_rng(0)  # jitter of the dots only, so that repeated points show
    for col, skill in enumerate(skills):
        steps = np.concatenate([np.arange(len(s)) for s in sequences[skill]])
        motions = np.concatenate([np.asarray(s, float) for s in sequences[skill]])
        grid = np.linspace(0, max(len(s) for s in sequences[skill]) - 1, 200)
        for row, method in enumerate(("lwr", "gmr")):
            ax = axes[row, col]
            ax.plot(steps + rng.uniform(-0.12, 0.12, len(steps)), motions, ".", color="tab:red", ms=3,
                    label="demonstrations")
            ax.plot(grid, models[skill][method].predict(grid), color="tab:green", lw=1.4, label=method.upper())
            ax.axvline(lengths[skill] - 1, color="gray", ls=":", lw=0.8)
            ax.set_title(f"({'abcde'[col] if row == 0 else 'fghij'[col]}) {skill}, {method.upper()}", fontsize=8,
                         loc="left")
            ax.set_ylim(0, 13)
            ax.tick_params(labelsize=7)
            ax.grid(True, lw=0.3, alpha=0.5)
            ax.set_xlabel("step", fontsize=7)
    axes[0, 0].set_ylabel("motion number", fontsize=8)
    axes[1, 0].set_ylabel("motion number", fontsize=8)
    return png(fig)


def module_trajectories(mcap: Path) -> bytes:
    """Fig. 10: each module's axis positions over the sim time of one closed-loop run; asterisks
    where an IO instruction ended, the shaded spans where the target part was carried."""
    with Recording.open(mcap) as rec:
        table = rec.table("/joint_states")
        instructions = [m.payload for m in rec.messages("/amp/instruction")]
    fig = Figure(figsize=(9.5, 1.7 * len(MODULES) + 0.6), layout="constrained")
    fig.suptitle(f"Trajectories of each module, closed-loop run {mcap.stem} (cf. the paper's Fig. 10)",
                 fontsize=10, x=0.01, ha="left")
    axes = fig.subplots(len(MODULES), 1, sharex=True, squeeze=False)[:, 0]
    ios = [i["end"] for i in instructions if i["name"] == "IO"]
    for ax, (title, joints, scale, unit) in zip(axes, MODULES):
        for joint in joints:
            column = f"{joint}.position"
            if column in table:
                ax.plot(table.index, table[column] * scale, lw=1.1, label=joint)
                at = np.interp(ios, table.index, table[column] * scale)
                ax.plot(ios, at, "*", color="black", ms=5)
        ax.set_ylabel(unit, fontsize=8)
        ax.set_title(title, fontsize=8, loc="left")
        ax.legend(fontsize=7, loc="upper right", ncols=3)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.tick_params(labelsize=7)
    axes[-1].set_xlabel("sim time [s]", fontsize=8)
    return png(fig)


def assembly_keyframes(mcap: Path, camera: str = "overview") -> bytes:
    """Fig. 11: frames of ``camera`` at the start and at the end of each skill of a closed-loop run."""
    with Recording.open(mcap) as rec:
        demo = Demo({"demo": -1}, rec)
        frames = demo.keyframes(camera, [demo.phases[0][1]] + [end for _, _, end in demo.phases] if demo.phases
                                else [0.0, rec.duration])
    return keyframe_figure(frames, f"The assembly of the gear-piece onto the gear-shaft, camera {camera}, "
                                   f"{mcap.stem} (cf. the paper's Fig. 11)")
