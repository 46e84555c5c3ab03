"""Report sections of seed 001 runs (experiment=precision_align): the skill segmentation of the
demonstrations (Fig. 7), the learned actions (models/skill), the pose alignment's learning (Fig. 8)
and execution (Fig. 9), Table I from evaluation.json, and Table I over a sweep's seeds.

Active only for runs that have ``/demo/segment`` recordings, ``models/skill`` or a precision
evaluation.json (one with ``table1``); every other run gets nothing from here."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np
import yaml

from workbench.errors import RecordingError
from workbench.experiments.precision.action_models import frames_on, image_trajectories, is_skill, load_skill
from workbench.experiments.precision.execution import draw, simulate
from workbench.experiments.precision.figures import coupled_inference, image_pair, tracking, view_trajectories
from workbench.experiments.precision.insertion_report import (
    insertion_blocks,
    read_insertion_evaluation,
    skill_action_blocks,
)
from workbench.experiments.precision.segments import run_segments
from workbench.record.reader import Recording, decode_image
from workbench.record.rundir import RunDir
from workbench.report.document import Block, Figure, Heading, Para, Table
from workbench.report.format import mean_std, mean_std_cell, num, plural, vector
from workbench.vision.frames import EpipolarState

VIEWS = ("side", "mid")
IMAGE = "image_feature_guided"
QUANTITIES = (("position_px", "position error [px]"), ("position_um", "position error [µm]"),
              ("direction_deg", "direction error [°]"))
UNITS = {"position_px": "position [px]", "position_um": "position [µm]", "direction_deg": "direction [°]"}
FIGURES = ("rms", "max", "final")
ROLLOUT_STEPS = 500  # DS rollouts (dt = 1, the stepping mode) run this long at most
RANDOM_STARTS = 20  # Fig. 8b
CONVERGED_PX = 1.0  # a rollout has converged when it ends within this of the target
PAPER_TARGET = [-0.6, 0.8, -19.8]  # VII.B.2: the learned ξ* of the pose alignment, px
PAPER_PHI0 = [90.002, 90.006]  # VII.B.2: the coupled inference at ||ξ - ξ*|| = 0, deg
SIM_COLOR = (255, 0, 255)  # RGB: simulation-mode trajectory (Fig. 9a)
EXEC_COLOR = (0, 200, 255)  # RGB: measured execution trajectory (Fig. 9b)


# -- inputs ----------------------------------------------------------------------------------
def read_precision_evaluation(run_dir: Path) -> dict | None:
    """evaluation.json of a seed 001 run (it has ``executions`` and ``table1``), else None."""
    path = RunDir(run_dir).evaluation
    if not path.is_file():
        return None
    ev = json.loads(path.read_text())
    return ev if isinstance(ev, dict) and "table1" in ev and "executions" in ev else None


def read_skill_summary(run_dir: Path) -> dict | None:
    path = RunDir(run_dir).skill_summary
    return json.loads(path.read_text()) if path.is_file() else None


def evaluate_settings(run_dir: Path) -> dict:
    """The run's recorded ``evaluate`` settings (.hydra/config.yaml); {} without one. evaluation.json
    does not record the settings it was measured with, so command-line overrides of `workbench
    evaluate` are not seen here."""
    path = RunDir(run_dir).config_file
    try:
        return dict((yaml.safe_load(path.read_text()) or {}).get("evaluate") or {}) if path.is_file() else {}
    except yaml.YAMLError:
        return {}


def has_segments(run) -> bool:
    return any("/demo/segment" in d.recording.topics for d in run.demos)


def is_precision_run(run) -> bool:
    return (has_segments(run) or is_skill(RunDir(run.dir).skill)
            or read_precision_evaluation(run.dir) is not None)


# -- formatting ------------------------------------------------------------------------------
def _ranges(numbers: Iterable[int]) -> str:
    """[0, 1, 2, 5] -> '0–2, 5'."""
    ns, out = sorted(set(int(n) for n in numbers)), []
    for n in ns:
        if out and n == out[-1][1] + 1:
            out[-1][1] = n
        else:
            out.append([n, n])
    return ", ".join(f"{a}" if a == b else f"{a}–{b}" for a, b in out) or "-"


# -- 1. skill segmentation (Fig. 7) ----------------------------------------------------------
def segmentation_blocks(demos: list, outcomes: dict[int, str]) -> list[Block]:
    """Per stage of the demonstrations (``run_segments``' lists), what Algorithm 1 segmented."""
    stages: dict[int, list] = {}
    for segs in demos:
        for seg in segs:
            stages.setdefault(seg.index, []).append(seg)
    rows = []
    for index in sorted(stages):
        segs = stages[index]
        kinds = sorted({(s.name, s.action_class, s.controllers) for s in segs})
        steps = np.array([s.steps for s in segs], float)
        objects = segs[0].objects
        for k, (name, action_class, controllers) in enumerate(kinds):
            mine = [s for s in segs if (s.name, s.action_class, s.controllers) == (name, action_class, controllers)]
            st = np.array([s.steps for s in mine], float) if len(kinds) > 1 else steps
            rows.append([str(index + 1) if k == 0 else "", name, action_class, ", ".join(controllers),
                         ", ".join(f"{i}: {o}" for i, o in sorted(objects.items())) or "-",
                         f"{_ranges(s.demo for s in mine)} ({len(mine)})",
                         f"{st.mean():.1f} ± {st.std():.1f} ({st.min():.0f}–{st.max():.0f})"])
    sequences = {segs[0].demo: [(s.name, s.action_class, s.controllers) for s in segs] for segs in demos if segs}
    longest = max((len(s) for s in sequences.values()), default=0)
    full = {d: s for d, s in sequences.items() if len(s) == longest}
    reference = next(iter(full.values()), [])
    differ = [d for d, s in full.items() if s != reference]
    partial = {d: s for d, s in sequences.items() if len(s) < longest}
    not_prefix = [d for d, s in partial.items() if s != reference[:len(s)]]
    empty = [i for i, segs in enumerate(demos) if not segs]
    check = (f"Check: the {plural(len(full), 'demonstration')} with all {longest} stages (demos {_ranges(full)}) "
             + ("have the same stage sequence (name, action class, controllers)." if not differ else
                f"do NOT all have the same stage sequence: demos {_ranges(differ)} differ from demo "
                f"{next(iter(full))}'s."))
    if partial:
        check += (f" {plural(len(partial), 'demonstration')} (demos {_ranges(partial)}) have fewer stages"
                  + (", each the first stages of that sequence." if not not_prefix else
                     f"; demos {_ranges(not_prefix)} are not the first stages of that sequence."))
    if empty:
        check += f" Recordings without a closed segment: {len(empty)}."
    failed = sorted(d for d in sequences if outcomes.get(d, "success") != "success")
    if failed:
        check += (f" Demos {_ranges(failed)} did not end in success: `workbench learn` leaves them out.")
    return [Heading("Skill segmentation (Fig. 7)"),
            Para("Algorithm 1: every change of the teacher's selective attention (`/demo/attention`) closes a "
                 "skill segment and opens the next (`/demo/segment`); the attended variables of each step "
                 "are on `/demo/state`. Per stage: its abstract meaning, action class (from the attended "
                 "variables), the activated controllers, objects 1 and 2, the demonstrations it appears in "
                 "and its steps per demonstration (mean ± std, range). The paper segments its seven "
                 "sleeve-cavity demonstrations into nine stages."),
            Table(["stage", "name", "action class", "controllers", "objects", "demos (count)", "steps"], rows),
            Para(check)]


# -- 2. learned actions ----------------------------------------------------------------------
def action_blocks(run_dir: Path, summary: dict | None, actions: list | None) -> list[Block]:
    blocks: list[Block] = [Heading("Learned actions")]
    run = RunDir(run_dir)
    if summary is None:
        return blocks + [Para(f"No `{run.skill_summary.relative_to(run.path)}`: run `workbench learn` on this run.")]
    by_index = {a.index: a for a in actions or []}
    rows = []
    for a in summary.get("actions", []):
        unit = {"image_feature_guided": " px", "force_constrained": " µm"}.get(a["action_class"], "")
        act, extra = by_index.get(a["index"]), "-"
        if act is not None and "closed" in act.params:
            extra = "close" if act.params["closed"] else "open"
        elif act is not None and "volume" in act.params:
            extra = f"{act.params['volume']:.1f} nl"
        rows.append([str(a["index"] + 1), a["name"], a["action_class"], ", ".join(a["controllers"]),
                     f"{len(a['demos'])} ({_ranges(a['demos'])})",
                     vector(a.get("target")) + (unit if a.get("target") else ""),
                     "-" if a.get("components") is None else str(a["components"]),
                     "-" if a.get("stable") is None else ("yes" if a["stable"] else "NO"), extra])
    return blocks + [
        Para(f"One action instance per stage (`{run.skill.relative_to(run.path)}/`, seed {summary.get('seed', '-')}). "
             "Image feature guided motion: ξ = [u1, u2, v2] px (object 1 in frames on object 2), a stable DS (SEDS, or "
             "LPV-DS with learn.ds=lpvds) of K Gaussians and "
             "object 2's direction [φ1, φ2] coupled by GMR on ||ξ - ξ*||; force constrained motion: the "
             "manipulator's displacement ξm µm, the same DS, force coupled. *Stable*: every A_k + A_kᵀ negative "
             "definite (SEDS' global asymptotic stability conditions). The paper's pose alignment target is "
             f"ξ* = {vector(PAPER_TARGET)} px with K = 3 (VII.B.2; its frames' orientation may differ from ours)."),
        Table(["action", "name", "class", "controllers", "demos", "target ξ*", "K", "stable", "grip / glue"], rows)]


# -- 3. Fig. 8 -------------------------------------------------------------------------------
def _frame_coords(seg) -> np.ndarray:
    """The demonstration's object 1 position [u1, v1, u2, v2] in the frames on object 2, per step."""
    s = seg.states
    out = []
    for t in range(seg.steps):
        on2 = frames_on(s["Ip2"][t], s["Id2"][t])
        out.append(np.r_[on2[0].to_frame(s["Ip1"][t][:2]), on2[1].to_frame(s["Ip1"][t][2:])])
    return np.array(out)


def _complete(F, seg, t: int, xi: np.ndarray) -> np.ndarray:
    """[u1, u2, v2] (n, 3) -> [u1, v1, u2, v2] with v1 by eq. 11 in the frames on object 2 at step t
    of ``seg`` (NaN where the epipolar constraint leaves v1 undefined)."""
    s = seg.states
    state = EpipolarState(F, *frames_on(s["Ip2"][t], s["Id2"][t]))
    xi = np.atleast_2d(xi)
    try:
        return state.complete(xi)
    except ValueError:
        out = np.full((len(xi), 4), np.nan)
        for i, row in enumerate(xi):
            try:
                out[i] = state.complete(row)
            except ValueError:
                pass
        return out


def epipolar_px(F: np.ndarray, Ip) -> np.ndarray:
    """Per row of Ip [u1, v1, u2, v2] (px, images): the signed distance of (u2, v2) from the epipolar
    line of (u1, v1) in image 2 (F as x2ᵀ F x1 = 0); 0 for a consistent pair of features."""
    Ip = np.atleast_2d(np.asarray(Ip, float))
    x1, x2 = np.c_[Ip[:, :2], np.ones(len(Ip))], np.c_[Ip[:, 2:], np.ones(len(Ip))]
    lines = x1 @ np.asarray(F).T
    return np.einsum("ij,ij->i", x2, lines) / np.hypot(lines[:, 0], lines[:, 1])


def _settle(traj: np.ndarray, target: np.ndarray, tol: float = CONVERGED_PX) -> int | None:
    """First step at which ``traj`` stays within ``tol`` of ``target`` for good (None: never)."""
    d = np.linalg.norm(traj - target, axis=-1)
    outside = np.flatnonzero(d >= tol)
    if not len(outside):
        return 0
    return None if outside[-1] == len(d) - 1 else int(outside[-1] + 1)


def fig8_blocks(action, segs: list, seed: int) -> list[Block]:
    """Fig. 8 for one image feature guided action and its training segments."""
    F, target = np.asarray(action.params["F"]), np.asarray(action.target)
    pairs = [image_trajectories(s, F) for s in segs]
    xs = [x for x, _ in pairs]
    demo_full = [_frame_coords(s) for s in segs]
    target_full = np.nanmean([_complete(F, s, s.steps - 1, target)[0] for s in segs], axis=0)
    starts = np.array([x[0] - target for x in xs])
    rolls = action.ds.rollout(starts, 1.0, ROLLOUT_STEPS, certified=True) + target  # (n + 1, m, 3)
    roll_full = [_complete(F, s, 0, rolls[:, i]) for i, s in enumerate(segs)]
    labels = [str(i + 1) for i in range(len(segs))]
    name = action.name
    blocks: list[Block] = [
        Heading(f"{name}: learning (Fig. 8)"),
        Para(f"Action {action.index + 1} ({action.action_class}, {', '.join(action.controllers)}), learned from "
             f"{plural(len(segs), 'demonstration')} (demos {_ranges(s.demo for s in segs)}, numbered 1–{len(segs)} "
             f"at their "
             f"start points below). Object 1's position is shown in the frames on object 2 ({{RI1}} side view, "
             f"{{RI2}} mid view); the demonstrations as measured, the DS rollouts (dt = 1, at most "
             f"{ROLLOUT_STEPS} steps) from each demonstration's start state with v1 recovered by the epipolar "
             f"constraint (eq. 11) in the frames of that demonstration's first step. Target ξ* = "
             f"{vector(target.tolist())} px (magenta), {type(action.ds).__name__} K = {action.ds.n_components}, "
             f"stable: {'yes' if action.ds.is_stable() else 'NO'}.")]
    blocks.append(Figure(f"precision_fig8a_{action.index:02d}.png",
                         view_trajectories(demo_full, roll_full, target_full,
                                           f"Fig. 8(a) {name}: demonstrations and DS rollouts from their starts",
                                           labels=labels),
                         f"Fig. 8(a): {name}, demonstrations (solid, numbered) and DS rollouts from the same "
                         "start states (dashed), target ξ* magenta"))
    residual = np.abs(np.concatenate([epipolar_px(F, s.states["Ip1"]) for s in segs]))
    blocks.append(Para(f"Epipolar consistency of the demonstrations' object 1 features: (u2, v2) lies "
                       f"{residual.mean():.2f} px (max {residual.max():.2f}) from the epipolar line of (u1, v1) on "
                       "average: the offset in v1 between the rollouts' and the demonstrations' starts in (a). "
                       "The reduced state drops v1 and eq. 11 puts it back on that line, so features "
                       "off the line by this much cannot match a reference exactly: about this much tracking "
                       "error remains in execution, split between the views."))
    rows = []
    for i, (seg, x) in enumerate(zip(segs, xs)):
        traj = rolls[:, i]
        near = np.linalg.norm(traj[:, None] - x[None], axis=-1).min(axis=1).mean()
        settle = _settle(traj, target)
        rows.append([str(i + 1), str(seg.demo), num(np.linalg.norm(x[0] - target), 1, finite=True), str(len(x)),
                     "-" if settle is None else str(settle), num(np.linalg.norm(traj[-1] - target), 3, finite=True),
                     num(np.linalg.norm(x[-1] - target), 2, finite=True), num(near, 2, finite=True)])
    blocks.append(Table(["#", "demo", "start ||ξ - ξ*|| [px]", "demo steps", "rollout steps to < 1 px",
                         "rollout final ||ξ - ξ*|| [px]", "demo final ||ξ - ξ*|| [px]",
                         "rollout to demo, mean distance [px]"], rows))

    # (b) unseen starts: the demonstrations' start states offset at random
    rng = np.random.default_rng(seed)
    lo, hi = starts.min(axis=0), starts.max(axis=0)
    span = np.where(hi - lo > 0, hi - lo, np.abs(starts).mean(axis=0) + 1.0)
    offsets = rng.uniform(lo - 0.5 * span, hi + 0.5 * span, size=(RANDOM_STARTS, starts.shape[1]))
    rand = action.ds.rollout(offsets, 1.0, ROLLOUT_STEPS, certified=True) + target
    final = np.linalg.norm(rand[-1] - target, axis=1)
    ok = final < CONVERGED_PX
    settles = [_settle(rand[:, i], target) for i in range(RANDOM_STARTS)]
    done = [s for s in settles if s is not None]
    rand_full = [_complete(F, segs[0], 0, rand[:, i]) for i in range(RANDOM_STARTS)]
    blocks += [Para(f"Fig. 8(b): {RANDOM_STARTS} unseen start states, uniform (seed {seed}) within the "
                    f"demonstrations' start range (relative to ξ*) widened by 50 % of its span on each side: "
                    f"{vector(lo - 0.5 * span)} to {vector(hi + 0.5 * span)} px. **{int(ok.sum())} of "
                    f"{RANDOM_STARTS} converge** (end within {CONVERGED_PX:g} px of ξ* after {ROLLOUT_STEPS} "
                    f"steps); largest final distance {num(final.max(), 3, finite=True)} px"
                    + (f"; steps to < 1 px: median {np.median(done):.0f}, max {max(done)}." if done else ".")
                    + " The paper: all simulation trajectories are globally asymptotically stable and similar "
                      "to the demonstrations. v1 as in (a), in the frames of the first demonstration's start."),
               Figure(f"precision_fig8b_{action.index:02d}.png",
                      view_trajectories([], rand_full, target_full,
                                        f"Fig. 8(b) {name}: DS rollouts from {RANDOM_STARTS} random starts "
                                        f"({int(ok.sum())} converge)", ok=ok.tolist()),
                      f"Fig. 8(b): {name}, DS rollouts from random start states (red: not within "
                      f"{CONVERGED_PX:g} px of ξ* at the end)")]

    # (c) the coupled directional inference
    coupled = action.coupled
    progress = [np.linalg.norm(x - x[-1], axis=1) for x in xs]  # as fitted: each demo relative to its end
    phis = [p for _, p in pairs]
    grid = np.linspace(0.0, 1.05 * max(p.max() for p in progress), 200)
    mean = coupled.predict(grid)
    lower, upper = coupled.band(grid, k=3.0)
    width = upper - lower
    mid = len(grid) // 2
    blocks += [Para(f"Fig. 8(c): object 2's direction [φ1, φ2] in the frames on object 1 against ||ξ - ξ*|| "
                    f"(each demonstration relative to its own end, as `workbench learn` fits it), the GMR "
                    f"conditional mean (K = {coupled.n_components}) and its 3σ band. At ||ξ - ξ*|| = 0 the "
                    f"inference gives {vector(mean[0].tolist(), 3)}° (paper: {vector(PAPER_PHI0, 3)}°: parallel "
                    f"axes once the positions are aligned); the band's width is {vector(width[0].tolist(), 2)}° "
                    f"there, {vector(width[mid].tolist(), 2)}° at {grid[mid]:.1f} px and "
                    f"{vector(width[-1].tolist(), 2)}° "
                    f"at {grid[-1]:.1f} px (paper: narrowing as object 1 approaches the target)."),
               Figure(f"precision_fig8c_{action.index:02d}.png",
                      coupled_inference(progress, phis, grid, mean, lower, upper,
                                        f"Fig. 8(c) {name}: coupled directional inference"),
                      f"Fig. 8(c): {name}, demonstrations' [φ1, φ2] (points), GMR mean (blue), 3σ band (cyan)")]
    return blocks


# -- 4. Fig. 9 -------------------------------------------------------------------------------
def _execution_mcap(run_dir: Path, run: dict) -> Path | None:
    candidates = []
    executions = RunDir(run_dir).executions
    if run.get("mcap"):
        candidates += [Path(run["mcap"]), executions / Path(run["mcap"]).name]
    candidates.append(executions / f"exec_{int(run.get('run', 0)):02d}.mcap")
    return next((p for p in candidates if p.is_file()), None)


def _frame_at(recording, camera: str, t: float) -> np.ndarray | None:
    best = None
    for time, data in recording.frames(camera):
        if best is None or abs(time - t) < abs(best[0] - t):
            best = (time, data)
    if best is None:
        return None
    return decode_image(best[1])


def fig9_blocks(run_dir: Path, ev: dict, actions: list, settings: dict) -> list[Block]:
    """Fig. 9 from the first execution's recording: images with the simulation-mode and the executed
    trajectories, and the side view's tracking of the references."""
    blocks: list[Block] = [Heading("Pose alignment: execution (Fig. 9)")]
    runs = ev.get("executions") or []
    if not runs:
        return blocks + [Para("evaluation.json holds no execution.")]
    first = runs[0]
    path = _execution_mcap(run_dir, first)
    if path is None:
        return blocks + [Para(f"Execution {first.get('run', 0)}'s recording is missing (`{first.get('mcap')}`).")]
    action = next((a for a in actions if a.index == 0), None)
    perturb = int(settings.get("perturb_step", 9))
    try:
        with Recording.open(path) as rec:
            att = {m.payload["segment"]: m.payload for m in rec.messages("/demo/attention")}
            seg = next((i for i, a in sorted(att.items()) if a["action_class"] == IMAGE), None)
            if seg is None:
                return blocks + [Para(f"`{path.name}` has no image feature guided segment.")]
            rows = sorted(((m.time, m.payload) for m in rec.messages("/demo/state") if m.payload["segment"] == seg),
                          key=lambda r: r[1]["t"])
            closes = [m.payload for m in rec.messages("/demo/segment")
                      if m.payload["event"] == "close" and m.payload["segment"] == seg]
            if not rows:
                return blocks + [Para(f"`{path.name}`: the pose alignment recorded no state.")]
            t_end = closes[0]["end"] if closes else rows[-1][0]
            start = {v: _frame_at(rec, v, rows[0][0]) for v in VIEWS}
            end = {v: _frame_at(rec, v, t_end) for v in VIEWS}
    except RecordingError as exc:
        return blocks + [Para(f"`{path}`: unreadable ({exc}).")]
    states = [r for _, r in rows]
    outcome = next((a for a in first.get("actions", []) if a.get("index") == 0), {})
    status = ("succeeded" if outcome.get("ok") else f"failed: {outcome.get('error', first.get('outcome', '-'))}")
    ended = int(outcome.get("steps", len(states)))
    if perturb < 0:
        lifted = "Object 2 is not lifted (`evaluate.perturb_step` = -1)."
    else:
        lifted = (f"Object 2 is lifted at step {perturb} (`evaluate.perturb_step`, from the run's recorded config)"
                  + ("." if len(states) > perturb else
                     ": the action stopped at that step, right after the lift, before its state was recorded."
                     if ended == perturb and not outcome.get("ok", True) else
                     ": the action ended before that step, so this execution shows no perturbation."))
    blocks.append(Para(f"Execution {first.get('run', 0)} (`{path.name}`), action \"{att[seg].get('name', '')}\": "
                       f"{len(states)} steps recorded, {status}. {lifted}"))
    measured = np.array([s["Ip1"] for s in states], float)
    sim = None
    if action is not None and action.ds is not None:
        values = {k: states[0][k] for k in ("Ip1", "Id1", "Ip2", "Id2")}
        try:
            sim = simulate(action, values, n_steps=int(settings.get("max_steps", 120)),
                           eps=float(settings.get("stop_threshold", 0.3)))
        except ValueError as exc:
            blocks.append(Para(f"Simulation mode failed from the start features: {exc}"))
    if all(img is not None for img in start.values()):
        panels = []
        for i, v in enumerate(VIEWS):
            img = start[v]
            if sim is not None:
                img = draw(img, sim["px"][:, 2 * i:2 * i + 2], SIM_COLOR)
            panels.append((f"{v} view, start", img))
        steps = "-" if sim is None else str(len(sim["px"]) - 1)
        blocks.append(Figure("precision_fig9a.png",
                             image_pair(panels, f"Fig. 9(a): start images, simulation-mode trajectory ({steps} steps)"),
                             "Fig. 9(a): the start images with the simulation-mode trajectory of object 1's position "
                             "(magenta; green circle: start, filled dot: end)"))
    if all(img is not None for img in end.values()):
        panels = [(f"{v} view, end", draw(end[v], measured[:, 2 * i:2 * i + 2], EXEC_COLOR))
                  for i, v in enumerate(VIEWS)]
        blocks.append(Figure("precision_fig9b.png",
                             image_pair(panels, f"Fig. 9(b): end images, executed trajectory ({len(states)} steps)"),
                             "Fig. 9(b): the end images with object 1's measured trajectory (blue)"))
    ref = [s for s in states if "ref_Ip1" in s]
    if action is not None and "F" in action.params:
        F = np.asarray(action.params["F"])
        meas = np.abs(epipolar_px(F, measured))
        text = (f"Epipolar consistency: the measured object 1 features lie {meas.mean():.2f} px (max "
                f"{meas.max():.2f}) from the epipolar line")
        if ref:
            refs = np.abs(epipolar_px(F, [s["ref_Ip1"] for s in ref]))
            text += f", the references {refs.mean():.2f} px (max {refs.max():.2f})"
        blocks.append(Para(text + " (mid view point from the side view point's line, F from the cameras' "
                           "projections): features off the line cannot match a reference on it exactly, which "
                           "leaves a tracking error of about that size."))
    if ref:
        t, t_ref = np.array([s["t"] for s in states]), np.array([s["t"] for s in ref])
        Ip1, rIp1 = measured, np.array([s["ref_Ip1"] for s in ref])
        Id2, rId2 = np.array([s["Id2"] for s in states]), np.array([s["ref_Id2"] for s in ref])
        position = [(f"{v} view: object 1 {c} [px]", t, Ip1[:, 2 * i + j], t_ref, rIp1[:, 2 * i + j])
                    for i, v in enumerate(VIEWS) for j, c in enumerate("uv")]
        direction = [(f"{v} view: object 2 θ{i + 1} [deg]", t, Id2[:, i], t_ref, rId2[:, i])
                     for i, v in enumerate(VIEWS)]
        blocks += [Figure("precision_fig9c.png",
                          tracking(position, "Fig. 9(c): object 1's position, reference vs measured", perturb),
                          "Fig. 9(c): object 1's image position over the steps (side view as in the paper, mid "
                          "view below), the reference sent one step earlier vs the measured position"),
                   Figure("precision_fig9d.png",
                          tracking(direction, "Fig. 9(d): object 2's direction, reference vs measured", perturb),
                          "Fig. 9(d): object 2's image direction over the steps (side view as in the paper, mid "
                          "view beside), the reference (coupled inference) vs measured")]
    else:
        blocks.append(Para("No step after the first: no reference to compare with (Fig. 9c, d left out)."))
    return blocks


# -- 5. Table I and the outcomes ---------------------------------------------------------------
def paper_cell(value) -> str:
    """A paper's Table I figure: a number, or a [low, high] range (its µm: the magnification is not given)."""
    if isinstance(value, (list, tuple)):
        return f"{value[0]:.1f}–{value[1]:.1f}"
    return num(value, 2, finite=True)


def table1_rows(table: dict, paper: dict | None, label: str) -> list[list[str]]:
    rows = []
    for view in VIEWS:
        if view not in table:
            continue
        rows.append([view, label, *[mean_std_cell(table[view][q][f], 2) if q in table[view] else "–"
                                    for q, _ in QUANTITIES for f in FIGURES]])
        if paper and view in paper:
            rows.append(["", "paper", *[paper_cell(paper[view][q][f]) if q in paper[view] else "–"
                                        for q, _ in QUANTITIES for f in FIGURES]])
    return rows


TABLE1_COLUMNS = ["view", "", *[f"{UNITS[q]} {f}" for q, _ in QUANTITIES for f in FIGURES]]


def table1_blocks(ev: dict) -> list[Block]:
    runs = ev.get("executions") or []
    ok = sum(bool(r.get("success")) for r in runs)
    blocks: list[Block] = [Heading("Table I: tracking errors of the pose alignment execution")]
    t1 = ev.get("table1")
    if not t1:
        blocks.append(Para("No Table I: no execution recorded."))
    else:
        blocks += [Para("Per view, the distance between object 1's position reference (sent at step t) and its "
                        "position measured at step t + 1 (px, and µm at the object: px times the view's "
                        "pixel size at the triangulated object point, "
                        + ", ".join(f"{v} {t1['table'][v]['pixel_um']:.1f} µm" for v in VIEWS if "pixel_um" in t1["table"].get(v, {}))
                        + "), and likewise object 2's direction (°): RMS, "
                        f"maximum and final value per execution, as mean ± std over the "
                        f"{plural(len(t1.get('runs', [])), 'execution')} ({ok} of {len(runs)} succeeded; failed ones "
                        "count up to where they stopped). "
                        "Paper: one execution; its µm are a range, its pixels being 3.45 µm behind a 0.7-4.5x "
                        "microscope whose setting for Table I is not given."),
                   Table(TABLE1_COLUMNS, table1_rows(t1["table"], t1.get("paper"),
                                                     f"ours (n = {len(t1.get('runs', []))})"))]
        per = []
        for i, r in enumerate(t1.get("runs", [])):
            for view in VIEWS:
                per.append([str(i) if view == VIEWS[0] else "", view,
                            *[num(r[view][q][f], 2, finite=True) if q in r[view] else "–"
                              for q, _ in QUANTITIES for f in FIGURES],
                            str(r.get("steps", "-")) if view == VIEWS[0] else ""])
        if per:
            blocks += [Heading("Per execution", 3),
                       Table(["run", "view", *TABLE1_COLUMNS[2:], "steps"], per)]
    rows = []
    for r in runs:
        acts = "; ".join(f"{a.get('name', a.get('index'))}: {a.get('steps', '-')} steps"
                         + (f", {a['volume_nl']:.1f} nl" if a.get("volume_nl") is not None else "")
                         + ("" if a.get("ok") else f" ({a.get('error', 'failed')})") for a in r.get("actions", []))
        rows.append([str(r.get("run", "-")), "yes" if r.get("success") else "no", str(r.get("outcome", "-")),
                     acts or "-", num(r.get("height_mm"), 3, finite=True), num(r.get("lateral_um"), 1, finite=True),
                     f"`{Path(r['mcap']).name}`" if r.get("mcap") else "-"])
    rate = ev.get("success_rate")
    blocks += [Heading("Executions", 3),
               Para(f"Success rate {num(None if rate is None else 100 * rate, 0, finite=True)} % over "
                    f"{plural(len(runs), 'execution')} of the "
                    "learned skill (Algorithm 2, the FSM over the actions run). Final height: object 1's end above "
                    "object 2's bottom; lateral: their axes' offset there."),
               Table(["run", "success", "outcome", "steps per action", "final height [mm]", "final lateral [µm]",
                      "recording"], rows)]
    return blocks


# -- the section ------------------------------------------------------------------------------
def precision_blocks(run) -> list[Block]:
    """Every seed 001 block of a ``Run``; [] when it is not a seed 001 run."""
    if not is_precision_run(run):
        return []
    run_dir = run.dir
    skill = RunDir(run_dir).skill
    blocks: list[Block] = []
    try:
        demos = run_segments(run_dir) if has_segments(run) else []
    except RecordingError as exc:
        demos = []
        blocks += [Heading("Skill segmentation (Fig. 7)"), Para(f"Segments unreadable: {exc}")]
    if demos:
        outcomes = {int(d.summary["demo"]): d.summary.get("outcome", "-") for d in run.demos}
        blocks += segmentation_blocks(demos, outcomes)
    summary = read_skill_summary(run_dir)
    actions = []
    if is_skill(skill):
        try:
            actions = load_skill(skill)
        except (ValueError, OSError, KeyError) as exc:
            blocks.append(Para(f"`{skill.relative_to(run_dir)}` unreadable: {exc}"))
    blocks += action_blocks(run_dir, summary, actions)
    stage = {}
    for segs in demos:
        for seg in segs:
            stage.setdefault(seg.index, {})[seg.demo] = seg
    study = read_insertion_evaluation(run_dir) is not None  # its section draws the force actions (Fig. 10)
    for action in actions:
        segs = [stage.get(action.index, {}).get(d) for d in action.params.get("demos", [])]
        segs = [s for s in segs if s is not None and s.steps > 0]
        if action.action_class != IMAGE:  # force constrained (Fig. 10a, b, 11c, d) and glue actions
            blocks += [] if study else skill_action_blocks(action, segs)
            continue
        if action.ds is None or action.coupled is None:
            continue
        if not segs:
            blocks.append(Para(f"{action.name}: its demonstrations' segments are not in this run's recordings."))
            continue
        blocks += fig8_blocks(action, segs, int(run.seed or 0))
    ev = read_precision_evaluation(run_dir)
    insertion = insertion_blocks(run)  # [] unless evaluation.json has an insertion study
    if ev is not None:
        blocks += fig9_blocks(run_dir, ev, actions, evaluate_settings(run_dir))
        blocks += table1_blocks(ev)
    elif actions and not insertion:
        blocks.append(Para("No precision evaluation.json: run `workbench evaluate` for Fig. 9 and Table I."))
    return blocks + insertion


def precision_section(run) -> Iterable[Block]:
    """The report section (see sections.py)."""
    return precision_blocks(run)


# -- sweep --------------------------------------------------------------------------------------
def sweep_blocks(groups: dict[str, list[Path]]) -> list[Block]:
    """Table I per setting (the non-seed swept overrides) and view as mean ± std over the jobs with a
    precision evaluation.json (of each job's mean over its executions), and their success rate; []
    when no job has one."""
    evals = {setting: [e for e in map(read_precision_evaluation, jobs) if e is not None and e.get("table1")]
             for setting, jobs in groups.items()}
    if not any(evals.values()):
        return []
    paper = next(e["table1"].get("paper") for evs in evals.values() for e in evs)
    rows = []
    for setting, evs in evals.items():
        if not evs:
            continue
        for k, view in enumerate(VIEWS):
            rows.append([(f"`{setting}`" if setting != "(all jobs)" else setting) if k == 0 else "",
                         str(len(evs)) if k == 0 else "", view,
                         *[mean_std([e["table1"]["table"][view][q][f]["mean"] for e in evs
                                     if q in e["table1"]["table"][view]], finite=True)
                           for q, _ in QUANTITIES for f in FIGURES],
                         mean_std([100 * e.get("success_rate", 0.0) for e in evs], 0, finite=True) if k == 0 else ""])
    if paper:
        for k, view in enumerate(VIEWS):
            rows.append(["paper (Table I)" if k == 0 else "", "", view,
                         *[paper_cell(paper[view][q][f]) if q in paper[view] else "–"
                           for q, _ in QUANTITIES for f in FIGURES], ""])
    return [Heading("Table I over seeds"),
            Para("Pose alignment tracking errors: mean ± sample standard deviation over the jobs of each setting "
                 "(the swept overrides other than `seed`) that have a precision evaluation.json, of each job's "
                 "mean over its executions; success rate of the executions likewise."),
            Table(["setting", "jobs", "view", *TABLE1_COLUMNS[2:], "success [%]"], rows)]
