"""Report section of seed 001's insertion study (experiment=insertion_stiffness, section VII.B.4-5):
Table II (time steps, max force error and success per stiffness modulation method and attitude,
beside the paper's), Fig. 10 (the learned force constrained action: demonstrated motion and a DS
rollout, the coupled force inference with its ±3σ band, the stiffness profile, and each method's
execution under one attitude), the same table over a sweep's jobs, and ``insertion.csv``.

Active only for runs whose evaluation.json has ``insertion`` (`workbench evaluate` with
``evaluate.attitudes``); every other run gets nothing from here but ``skill_action_blocks``, which
the precision section calls for every force constrained action of a learned skill (its motion and
coupled force figures: Fig. 10a, b for the compliant insertion, Fig. 11c, d for the needle descent)
and every glue action (its volume)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np
from matplotlib.figure import Figure as MplFigure

from workbench.control.stiffness import profile_factors
from workbench.errors import RecordingError
from workbench.experiments.precision.action_models import force_trajectories, load_skill
from workbench.experiments.precision.insertion import PAPER_TABLE2, insertion_trajectories, table2, write_csv
from workbench.experiments.precision.segments import run_segments
from workbench.record.rundir import RunDir
from workbench.report.document import Block, Figure, Heading, Para, Table
from workbench.report.figures import png
from workbench.report.format import mean_std_cell, num, plural, vector

CSV = "insertion.csv"
FORCE = "force_constrained"
ROLLOUT_STEPS = 2000  # the DS rollout of Fig. 10(a) stops here at the latest
ROLLOUT_TOL_UM = 1.0  # ... or once a step is shorter than this
ROLLOUT_CHUNK = 50  # steps rolled out between checks for a short one
BAND_K = 3.0
FIG_ATTITUDE = "B"  # Fig. 10(c)-(e) of the paper: attitude B
AXES = ("x", "y", "z")
METHOD_COLORS = {"proposed": "tab:blue", "stiffness_profile": "tab:green", "constant": "tab:red"}
TABLE2_COLUMNS = ["method", "attitude", "runs", "time steps", "max force error [mN]", "success [%]",
                  "paper: time steps", "paper: max force error [mN]"]


# -- inputs ----------------------------------------------------------------------------------
def read_insertion_evaluation(run_dir: Path) -> dict | None:
    """evaluation.json's ``insertion`` ({runs, table2, paper}) of a run, else None."""
    path = RunDir(run_dir).evaluation
    if not path.is_file():
        return None
    try:
        ev = json.loads(path.read_text())
    except ValueError:
        return None
    ins = ev.get("insertion") if isinstance(ev, dict) else None
    return ins if isinstance(ins, dict) and "runs" in ins else None


def execution_mcap(run_dir: Path, row: dict) -> Path | None:
    """The recording of one study run (its recorded path, or the same name under the run's
    executions/ when the run directory has moved)."""
    if not row.get("mcap"):
        return None
    path = Path(row["mcap"])
    return next((p for p in (path, RunDir(run_dir).executions / path.name) if p.is_file()), None)


def insertion_csv(run_dirs: Iterable[Path], out_dir: Path) -> Path | None:
    """``out_dir``/insertion.csv: the study runs of every run in ``run_dirs`` (in that order), one
    line each (eval.insertion.COLUMNS); None, writing nothing, when none has an insertion study."""
    rows = [r for d in run_dirs for r in (read_insertion_evaluation(d) or {}).get("runs", [])]
    return write_csv(rows, Path(out_dir) / CSV) if rows else None


# -- Table II --------------------------------------------------------------------------------
def _paper(paper: dict, method: str, attitude: str) -> tuple[str, str]:
    cell = (paper or {}).get(method, {}).get(attitude)
    return ("-", "-") if not cell else (f"{cell[0]:.0f}", f"{cell[1]:.1f}")


def table2_rows(table: dict, paper: dict, prefix: list[str] | None = None) -> list[list[str]]:
    rows = []
    for method, by_att in table.items():
        for k, (att, c) in enumerate(sorted(by_att.items())):
            rows.append([*(prefix or []), method if k == 0 else "", att, str(c["runs"]),
                         mean_std_cell(c["time_steps"], 1), mean_std_cell(c["max_force_error_mN"], 1),
                         num(100 * c["success_rate"], 0, finite=True), *_paper(paper, method, att)])
    return rows


QUANTITIES_PARA = (
    "*Time steps*: the control steps of the insertion (stepping mode, one DS step each, the first "
    "recorded state not counted). *Max force error*: max over the run's steps and the three axes of "
    "|f_i(t) − f_ri(t)| (mN), f the measured contact force in the manipulator frame {Rm} and f_r the "
    "desired force the action inferred for that step (the coupled GMR's mean at ||ξm − ξm*||). "
    "*Success*: the action converged, object 1 ended within `evaluate.depth_tolerance` of the "
    "demonstrated depth, and no force exceeded `evaluate.force_limit`. Methods: *proposed* modulates the "
    "stiffness by the force's position in the ±3σ band (eq. 12), *stiffness_profile* follows the learned "
    "profile γ over the motion, *constant* keeps Γ = 1. Attitudes: object 1's inclination [side, mid "
    "view] (deg) set before the insertion (A: [90, 90], B: [90.5, 90.5], C: [89.5, 89.5], D: [89.5, 90.5], "
    "E: [90.5, 89.5]).")


# -- figures ---------------------------------------------------------------------------------
def _grid(ax, xlabel: str, ylabel: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel, fontsize=9)
    ax.grid(True, lw=0.3, alpha=0.6)


def motion_figure(demos: list[np.ndarray], rollout: np.ndarray, target: np.ndarray, title: str) -> bytes:
    """ξm per axis against the step: the demonstrations (solid), the DS rollout (dashed black) and
    the target ξm* (magenta); a fourth panel z against the lateral distance from the start."""
    fig = MplFigure(figsize=(14, 3.8), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    axes = fig.subplots(1, 4, squeeze=True)
    for i, ax in enumerate(axes[:3]):
        for n, x in enumerate(demos):
            ax.plot(np.arange(len(x)), x[:, i], "-", color=f"C{n % 10}", lw=1.0, alpha=0.8,
                    label="demonstrations" if n == 0 else None)
        ax.plot(np.arange(len(rollout)), rollout[:, i], "--", color="black", lw=1.0, label="DS rollout")
        ax.axhline(target[i], color="magenta", lw=0.8, ls=":", label="target ξm*")
        _grid(ax, "step", f"ξm {AXES[i]} [µm]")
    ax = axes[3]
    for n, x in enumerate(demos):
        ax.plot(np.linalg.norm(x[:, :2], axis=1), x[:, 2], "-", color=f"C{n % 10}", lw=1.0, alpha=0.8)
    ax.plot(np.linalg.norm(rollout[:, :2], axis=1), rollout[:, 2], "--", color="black", lw=1.0)
    ax.plot(np.linalg.norm(target[:2]), target[2], "*", color="magenta", ms=12, mec="black", mew=0.5)
    _grid(ax, "lateral ||(x, y)|| [µm]", "ξm z [µm]")
    axes[0].legend(fontsize=8, loc="best")
    return png(fig)


def band_figure(progress: list[np.ndarray], values: list[np.ndarray], grid: np.ndarray, mean: np.ndarray,
                lower: np.ndarray | None, upper: np.ndarray | None, title: str, ylabels: list[str],
                xlabel: str = "||ξm − ξm*|| [µm]", band_label: str = "±3σ band") -> bytes:
    """Per component: the demonstrations' values against progress (points), the GMR mean (blue)
    and, when given, its band (cyan, dashed)."""
    fig = MplFigure(figsize=(14, 3.8), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    for i, ax in enumerate(fig.subplots(1, len(ylabels), squeeze=True)):
        for n, (p, y) in enumerate(zip(progress, values)):
            ax.plot(p, y[:, i], ".", color="0.45", ms=3, label="demonstrations" if n == 0 else None)
        ax.plot(grid, mean[:, i], color="tab:blue", lw=1.5, label="GMR mean")
        if lower is not None:
            ax.plot(grid, lower[:, i], "--", color="c", lw=1.0, label=band_label)
            ax.plot(grid, upper[:, i], "--", color="c", lw=1.0)
        ax.invert_xaxis()  # the motion runs towards ξm* (progress 0)
        _grid(ax, xlabel, ylabels[i])
    fig.axes[0].legend(fontsize=8, loc="best")
    return png(fig)


def methods_figure(trajs: dict[str, dict], key: str, title: str, ylabels: list[str], reference: bool = False) -> bytes:
    """One panel per component of ``key`` (or of derived z / lateral for key "motion") against the
    step, one colour per method; ``reference`` adds each method's f_r dashed."""
    fig = MplFigure(figsize=(14, 3.8), layout="constrained")
    fig.suptitle(title, fontsize=10, x=0.01, ha="left")
    axes = np.atleast_1d(fig.subplots(1, len(ylabels), squeeze=True))
    for method, tr in trajs.items():
        color = METHOD_COLORS.get(method)
        t = np.arange(len(tr["m"]))
        if key == "motion":
            series = np.c_[tr["m"][:, 2], np.linalg.norm(tr["m"][:, :2], axis=1)]
        else:
            series = tr[key]
        for i, ax in enumerate(axes):
            ax.plot(t, series[:, i], "-", color=color, lw=1.2, label=method)
            if reference:
                ax.plot(t, tr["f_ref"][:, i], "--", color=color, lw=0.8, alpha=0.7,
                        label=f"{method}: f_r" if i == 0 else None)
    for ax, label in zip(axes, ylabels):
        _grid(ax, "time step", label)
    axes[0].legend(fontsize=8, loc="best")
    return png(fig)


# -- Fig. 10(a, b), Fig. 11(c, d): learning of a force constrained action ------------------------
# paper figure and panels per action name; other force constrained actions get neutral titles
FIG_PANELS = {"compliant insertion": ("10", "a", "b"), "needle descent": ("11", "c", "d")}
PAPER_NOTES = {  # section VII.B.6
    "needle descent": "paper: ξm* = [0, 0, −190] µm, fz ≈ 50 mN at contact, arising within 15 µm of ξm*"}
CONTACT_MN = 5.0  # |f| above this counts as contact


def ds_rollout(ds, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``ds.rollout`` (x_{t+1} = x_t + f(x_t), dt = 1) from ``start`` (µm from the demo start), in the
    DS' frame relative to ``target``, up to the first step shorter than ROLLOUT_TOL_UM (at most
    ROLLOUT_STEPS steps; rolled out ROLLOUT_CHUNK at a time, so it stops soon after); (n, 3) µm from
    the start."""
    path = np.atleast_2d(np.asarray(start, float) - target)
    while len(path) <= ROLLOUT_STEPS:
        n = min(ROLLOUT_CHUNK, ROLLOUT_STEPS + 1 - len(path))
        path = np.vstack([path, ds.rollout(path[-1], 1.0, n, certified=True)[1:]])
        short = np.flatnonzero(np.linalg.norm(np.diff(path, axis=0), axis=1) < ROLLOUT_TOL_UM)
        if len(short):
            return path[:short[0] + 2] + target
    return path + target


def panels(name: str) -> dict[str, str]:
    """Titles and figure-file tags of an action's motion (a) and force (b) figures: Fig. 10(a, b) for
    the compliant insertion, Fig. 11(c, d) for the needle descent, neutral ones otherwise."""
    if name in FIG_PANELS:
        n, a, b = FIG_PANELS[name]
        return {"a": f"Fig. {n}({a})", "b": f"Fig. {n}({b})", "tag_a": f"fig{n}{a}", "tag_b": f"fig{n}{b}",
                "heading": f"Fig. {n}{a}, {b}"}
    return {"a": "Motion", "b": "Coupled force", "tag_a": "force_motion", "tag_b": "force_coupled",
            "heading": "force constrained motion"}


def contact_para(action, progress: list[np.ndarray], fs: list[np.ndarray], grid: np.ndarray) -> Para:
    """One line: the learned target ξm* and where the contact force arises (the coupled GMR's mean
    |f| and the demonstrations' |f| above CONTACT_MN), with the paper's figures where it has them."""
    line = f"{action.name}: learned target ξm* = {vector(np.asarray(action.target, float).tolist())} µm"
    if action.coupled is not None:
        mean = np.linalg.norm(action.coupled.predict(grid), axis=1)
        above = np.flatnonzero(mean > CONTACT_MN)
        if not len(above):
            line += f"; no contact learned (the GMR mean |f| stays below {CONTACT_MN:g} mN, max {mean.max():.1f})"
        else:
            lo, hi = grid[above.min()], grid[above.max()]
            span = ("over the whole motion" if len(above) == len(grid) else
                    f"at ||ξm − ξm*|| below {hi:.0f} µm" if above.min() == 0 else
                    f"at ||ξm − ξm*|| from {hi:.0f} to {lo:.0f} µm")
            line += f"; contact: the GMR mean |f| exceeds {CONTACT_MN:g} mN {span} ({mean[0]:.1f} mN at ξm*)"
    contact = [(p, np.linalg.norm(f, axis=1) > CONTACT_MN) for p, f in zip(progress, fs)]
    first = [p[np.argmax(c)] for p, c in contact if c.any()]  # each demo's progress at its first contact
    if first:
        line += (f", the demonstrations' |f| first at {num(float(np.mean(first)), 0, finite=True)} µm "
                 f"({len(first)} of {len(fs)} demos)")
    note = PAPER_NOTES.get(action.name)
    return Para(line + (f" ({note})." if note else "."))


def learning_blocks(action, segs: list, stem: str = "insertion", detail: bool = True, level: int = 3) -> list[Block]:
    """One force constrained action learned from ``segs`` (its demonstrations' segments): a heading,
    the target/contact line, the motion figure (demonstrations and a DS rollout) and the coupled
    force figure (GMR mean, ±3σ band), files ``stem``_<tag>_<index>.png (see ``panels``); ``detail``
    adds the insertion study's descriptions and the stiffness profile."""
    pairs = [force_trajectories(s) for s in segs]
    xs, fs = [x for x, _ in pairs], [f for _, f in pairs]
    target = np.asarray(action.target, float)
    progress = [np.linalg.norm(x - x[-1], axis=1) for x in xs]  # as fitted: each demo relative to its end
    grid = np.linspace(0.0, 1.05 * max(p.max() for p in progress), 200)
    name, fig = action.name, panels(action.name)
    blocks: list[Block] = [Heading(f"{name}: learning ({fig['heading']})", level),
                           contact_para(action, progress, fs, grid)]
    if action.ds is not None:
        roll = ds_rollout(action.ds, xs[0][0], target)
        final = np.linalg.norm(roll[-1] - target)
        if detail:
            blocks.append(Para(
                f"Action {action.index + 1} ({action.action_class}, {', '.join(action.controllers)}), learned from "
                f"{plural(len(segs), 'demonstration')} (demos {', '.join(str(s.demo) for s in segs)}). State: the "
                f"manipulator's displacement ξm from the action's start (µm, frame {{Rm}}); target ξm* = "
                f"{vector(target.tolist())} µm (the mean of the demonstrations' ends), {type(action.ds).__name__} K = "
                f"{action.ds.n_components}, stable: {'yes' if action.ds.is_stable() else 'NO'}. The DS rollout "
                f"x_(t+1) = x_t + f(x_t) starts at the first demonstration's start and runs until a step is "
                f"shorter than {ROLLOUT_TOL_UM:g} µm (at most {ROLLOUT_STEPS}): {len(roll) - 1} steps (the "
                f"demonstrations: {', '.join(str(len(x) - 1) for x in xs)}), ending "
                f"{num(final, 1, finite=True)} µm from ξm*."))
        blocks.append(Figure(
            f"{stem}_{fig['tag_a']}_{action.index:02d}.png",
            motion_figure(xs, roll, target, f"{fig['a']} {name}: demonstrated motion and DS rollout"),
            f"{fig['a']}: {name}, demonstrated ξm per axis and z against the lateral distance (solid), the DS "
            f"rollout from the first demonstration's start (dashed, {len(roll) - 1} steps, ending "
            f"{num(final, 1, finite=True)} µm from ξm*), target ξm* magenta"))
    if action.coupled is not None:
        mean = action.coupled.predict(grid)
        lower, upper = action.coupled.band(grid, k=BAND_K)
        width = upper - lower
        if detail:
            blocks.append(Para(
                f"{fig['b']}: the demonstrations' contact force [fx, fy, fz] (mN) against ||ξm − ξm*|| (each "
                f"demonstration relative to its own end, as `workbench learn` fits it), the coupled GMR's mean "
                f"(K = {action.coupled.n_components}: the desired force f_r of execution) and its ±3σ band "
                f"(eq. 12). At ||ξm − ξm*|| = 0: mean {vector(mean[0].tolist(), 2)} mN, band width "
                f"{vector(width[0].tolist(), 2)} mN; at {grid[-1]:.0f} µm: mean {vector(mean[-1].tolist(), 2)} mN, "
                f"width {vector(width[-1].tolist(), 2)} mN."))
        blocks.append(Figure(
            f"{stem}_{fig['tag_b']}_{action.index:02d}.png",
            band_figure(progress, fs, grid, mean, lower, upper, f"{fig['b']} {name}: coupled force inference",
                        [f"f{a} [mN]" for a in AXES]),
            f"{fig['b']}: {name}, demonstrated forces against ||ξm − ξm*|| (points), GMR mean (blue), ±3σ band "
            "(cyan)"))
    if detail and action.profile is not None:
        gamma = profile_factors([x - x[-1] for x in xs], fs)
        mean = np.clip(action.profile.predict(grid), 0.0, 1.0)
        blocks += [
            Para("Stiffness profile (the *stiffness_profile* method): the demonstrations' profile factor γ per "
                 "step and axis (from the windowed variances of motion and force: near 1 where the motion "
                 "varies little relative to the force) against ||ξm − ξm*||, and the GMR of γ "
                 f"(K = {action.profile.n_components}, clipped to [0, 1]) that execution follows; γ at "
                 f"||ξm − ξm*|| = 0: {vector(mean[0].tolist(), 2)}."),
            Figure(f"{stem}_profile_{action.index:02d}.png",
                   band_figure(progress, gamma, grid, mean, None, None,
                               f"{name}: learned stiffness profile γ over the motion",
                               [f"γ{a}" for a in AXES]),
                   "Stiffness profile: demonstrations' γ (points) and its GMR (blue)")]
    return blocks


def skill_action_blocks(action, segs: list) -> list[Block]:
    """The precision report's blocks of one learned action other than an image feature guided one:
    a force constrained action's ``learning_blocks`` (without the study's detail) from its training
    segments ``segs``, a glue action's dispensed volume; [] for the rest."""
    if action.action_class == "glue" and "volume" in action.params:
        return [Para(f"{action.name} (action {action.index + 1}, {', '.join(action.controllers)}): dispenses "
                     f"{action.params['volume']:.1f} nl of glue (learned: the mean volume its "
                     f"{plural(len(action.params.get('demos', [])), 'demonstration')} dispensed).")]
    if action.action_class != FORCE or action.ds is None or action.coupled is None:
        return []
    segs = [s for s in segs if s.steps > 1]
    if not segs:
        return [Para(f"{action.name}: its demonstrations' segments are not in this run's recordings.")]
    return learning_blocks(action, segs, stem="precision", detail=False, level=2)


def execution_blocks(run_dir: Path, runs: list[dict]) -> list[Block]:
    """Fig. 10(c)-(e): each method's first run under attitude B (else the first attitude)."""
    attitudes = list(dict.fromkeys(r["attitude"] for r in runs))
    if not attitudes:
        return []
    att = FIG_ATTITUDE if FIG_ATTITUDE in attitudes else attitudes[0]
    trajs, missing = {}, []
    for r in runs:
        if r["attitude"] != att or r["method"] in trajs:
            continue
        path = execution_mcap(run_dir, r)
        try:
            trajs[r["method"]] = insertion_trajectories(path) if path else None
        except (RecordingError, ValueError, OSError):
            trajs[r["method"]] = None
        if trajs[r["method"]] is None:
            missing.append(r["method"])
    trajs = {m: t for m, t in trajs.items() if t is not None}
    setting = next((r.get("setting") for r in runs if r["attitude"] == att), None)
    blocks: list[Block] = [
        Heading(f"Executions under attitude {att} (Fig. 10c-e)", 3),
        Para(f"The first run of each method under attitude {att} ({vector(setting, 1)}°), from its recording: "
             "(c) the motion ξm (z and the lateral distance ||(x, y)|| from the start, µm), (d) the contact "
             "force f (solid) and the desired force f_r (dashed), mN, (e) the stiffness factors Γ = diag(γx, "
             "γy, γz) the modulation applied (1: the controller's full stiffness)."
             + (f" Recordings missing or unreadable: {', '.join(missing)}." if missing else ""))]
    if not trajs:
        return blocks
    blocks += [
        Figure("insertion_fig10c.png",
               methods_figure(trajs, "motion", f"Fig. 10(c) motion, attitude {att}",
                              ["ξm z [µm]", "lateral ||(x, y)|| [µm]"]),
               f"Fig. 10(c): motion per method, attitude {att}"),
        Figure("insertion_fig10d.png",
               methods_figure(trajs, "f", f"Fig. 10(d) force, attitude {att}", [f"f{a} [mN]" for a in AXES],
                              reference=True),
               f"Fig. 10(d): force (solid) and desired force f_r (dashed) per method, attitude {att}"),
        Figure("insertion_fig10e.png",
               methods_figure(trajs, "gamma", f"Fig. 10(e) stiffness factors Γ, attitude {att}",
                              [f"γ{a}" for a in AXES]),
               f"Fig. 10(e): Γ per method, attitude {att}")]
    return blocks


# -- the section ------------------------------------------------------------------------------
def insertion_blocks(run, out_dir: Path | None = None) -> list[Block]:
    """Table II and Fig. 10 of a ``Run`` with an insertion study; [] otherwise. With ``out_dir``,
    also writes its insertion.csv there."""
    ins = read_insertion_evaluation(run.dir)
    if ins is None:
        return []
    if out_dir is not None:
        insertion_csv([run.dir], out_dir)
    runs = ins.get("runs", [])
    table = ins.get("table2") or table2(runs)
    blocks: list[Block] = [
        Heading("Insertion study (Table II, Fig. 10)"),
        Para(f"{plural(len(runs), 'recorded run')} of the learned insertion "
             f"(`{run.dir.name}/{RunDir(run.dir).executions.name}/`), "
             f"{len(table)} stiffness modulation methods × {len({r['attitude'] for r in runs})} attitudes; "
             "ours as mean ± std (population) over the runs of each cell; the paper reports one run each. "
             f"Per run: `{CSV}` beside this report (method, attitude, seed, time_steps, max_force_error_mN, "
             "success)."),
        Para(QUANTITIES_PARA),
        Heading("Table II", 3),
        Table(TABLE2_COLUMNS, table2_rows(table, ins.get("paper") or PAPER_TABLE2))]
    try:
        actions = [a for a in load_skill(RunDir(run.dir).skill) if a.action_class == FORCE]
    except (ValueError, OSError, KeyError):
        actions = []
    try:
        demos = run_segments(run.dir) if actions else []
    except RecordingError:
        demos = []
    for action in actions:
        segs = {s.demo: s for d in demos for s in d if s.index == action.index}
        segs = [segs[d] for d in action.params.get("demos", []) if d in segs and segs[d].steps > 1]
        if segs:
            blocks += learning_blocks(action, segs)
        else:
            blocks.append(Para(f"{action.name}: its demonstrations' segments are not in this run's recordings."))
    return blocks + execution_blocks(run.dir, runs)


# -- sweep --------------------------------------------------------------------------------------
def insertion_sweep_blocks(groups: dict[str, list[Path]]) -> list[Block]:
    """Table II per setting (the non-seed swept overrides) over every run of every job with an
    insertion study; [] when no job has one. The sweep's insertion.csv: ``insertion_csv``."""
    studies = {setting: [s for s in map(read_insertion_evaluation, jobs) if s is not None]
               for setting, jobs in groups.items()}
    if not any(studies.values()):
        return []
    paper = next((s.get("paper") for ss in studies.values() for s in ss if s.get("paper")), PAPER_TABLE2)
    rows = []
    for setting, ss in studies.items():
        if not ss:
            continue
        label = f"`{setting}`" if setting != "(all jobs)" else setting
        for k, row in enumerate(table2_rows(table2([r for s in ss for r in s["runs"]]), paper)):
            rows.append([label if k == 0 else "", str(len(ss)) if k == 0 else "", *row])
    return [Heading("Table II over seeds"),
            Para("Insertion study: per setting (the swept overrides other than `seed`), method and attitude, mean "
                 "± std (population) of the time steps and the max force error over all runs of all its jobs "
                 "with an insertion study, and the success rate of those runs; the paper's single run beside. "
                 f"Every run of every job: `{CSV}` beside this report."),
            Table(["setting", "jobs", *TABLE2_COLUMNS], rows)]
