"""`workbench evaluate` for seed 001 runs: execute the learned skill by Algorithm 2 (recorded like
demonstrations, ``<run>/executions/exec_NN``) and measure, from those recordings, Table I: the
visual controllers' tracking errors of the pose alignment per view (object 1's position in px and
in µm at the object, object 2's direction in deg: RMS, max, final), against the reference the action
sent one step earlier."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import scipy.linalg
from omegaconf import OmegaConf

from workbench.control.visual import triangulate
from workbench.experiment import structured
from workbench.experiments.precision.execution import executor_teacher
from workbench.experiments.precision.segments import projections
from workbench.record.reader import Recording
from workbench.record.recorder import Take, record_takes
from workbench.record.rundir import RunDir

VIEWS = ("side", "mid")
DEMO_OFFSET = 1000
# Table I of seed 001: tracking errors of the pose alignment execution
PAPER_TABLE1 = {"side": {"position_px": {"rms": 1.2, "max": 3.3, "final": 0.1},
                         "direction_deg": {"rms": 0.90, "max": 3.35, "final": 0.15}},
                "mid": {"position_px": {"rms": 3.8, "max": 7.4, "final": 0.4},
                        "direction_deg": {"rms": 0.51, "max": 1.34, "final": 0.13}}}
# the paper's object-space pixel: 3.45 µm sensor pixels behind 0.7-4.5x microscopes (section VII.A);
# the magnification of Table I's run is not given, so its errors in µm are a range
PAPER_PIXEL_UM = (3.45 / 4.5, 3.45 / 0.7)
for _view in PAPER_TABLE1.values():
    _view["position_um"] = {f: [v * PAPER_PIXEL_UM[0], v * PAPER_PIXEL_UM[1]] for f, v in _view["position_px"].items()}


def pixel_um(P: np.ndarray, X: np.ndarray) -> float:
    """Object-space size (µm) of a pixel of the camera with projection ``P`` (world mm -> px) at the
    world point ``X`` (mm): depth / focal length."""
    K = scipy.linalg.rq(P[:, :3])[0]  # P[:, :3] = K R
    scale = abs(K[2, 2])  # P up to scale: K[2, 2] = 1 and |P[2, :3]| = 1 in a normalised P
    return 1000.0 * abs(P[2] @ np.r_[X, 1.0]) / scale / (abs(K[1, 1]) / scale)


def tracking_errors(recording, segment: int = 0) -> dict:
    """Table I's figures of one execution's segment: per view, the distance between object 1's
    position reference (sent at step t) and its measured position at step t + 1 (px), and the
    same for object 2's direction (deg)."""
    if not isinstance(recording, Recording):
        with Recording.open(recording) as rec:
            return tracking_errors(rec, segment)
    rows = sorted((m.payload for m in recording.messages("/demo/state") if m.payload["segment"] == segment),
                  key=lambda r: r["t"])
    tracked = [r for r in rows[1:] if "ref_Ip1" in r]  # each with the reference sent one step earlier
    out = {}
    P = projections(recording, 0.0)  # the microscopes stand still during an execution
    for i, view in enumerate(VIEWS):
        pos = np.array([np.hypot(*(np.asarray(b["Ip1"][2 * i:2 * i + 2]) - np.asarray(b["ref_Ip1"][2 * i:2 * i + 2])))
                        for b in tracked])
        um = np.array([pixel_um(P[view], triangulate(P[VIEWS[0]], P[VIEWS[1]], b["Ip1"][:2], b["Ip1"][2:]))
                       for b in tracked])
        ang = [abs(b["Id2"][i] - b["ref_Id2"][i]) for b in tracked]
        out[view] = {name: _figures(values) for name, values in
                     (("position_px", pos), ("position_um", pos * um), ("direction_deg", ang))}
        out[view]["pixel_um"] = float(um.mean()) if len(um) else float("nan")
    out["steps"] = len(rows)
    return out


def _figures(values) -> dict:
    v = np.asarray(values, float)
    if not len(v):
        return {"rms": float("nan"), "max": float("nan"), "final": float("nan")}
    return {"rms": float(np.sqrt(np.mean(v ** 2))), "max": float(v.max()), "final": float(v[-1])}


def run_executions(run_dir: Path, job, n: int) -> list[dict]:
    """Execute the learned skill ``n`` times (demo numbers 1000 + i: new start poses), recorded."""
    cfg = structured(OmegaConf.to_container(job, resolve=True))
    cfg.demo.skill = str(RunDir(run_dir).skill)
    out_dir = RunDir.fresh_recordings(RunDir(run_dir).executions)  # a new evaluation's recordings
    takes = [Take(cfg, DEMO_OFFSET + i, out_dir / f"exec_{i:02d}", executor_teacher(cfg)) for i in range(n)]
    return [{"run": i, "success": summary["outcome"] == "success", **{
                k: summary.get(k) for k in ("outcome", "actions", "height_mm", "lateral_um", "start", "mcap")}}
            for i, summary in enumerate(record_takes(takes, int(cfg.jobs), "execute skill", "run"))]


def table1(runs: list[dict]) -> dict:
    """Per view and quantity, mean ± std over the executions of each of RMS, max and final."""
    per_run = [tracking_errors(r["mcap"]) for r in runs if r.get("mcap")]
    out = {}
    for view in VIEWS:
        out[view] = {}
        out[view]["pixel_um"] = float(np.nanmean([e[view]["pixel_um"] for e in per_run]))
        for q in ("position_px", "position_um", "direction_deg"):
            out[view][q] = {f: {"mean": float(np.nanmean([e[view][q][f] for e in per_run])),
                                "std": float(np.nanstd([e[view][q][f] for e in per_run]))}
                            for f in ("rms", "max", "final")}
    return {"table": out, "runs": per_run, "paper": PAPER_TABLE1}


def evaluate_skill(run_dir, job) -> dict:
    runs = run_executions(Path(run_dir), job, int(job.evaluate.executions))

    result = {"settings": OmegaConf.to_container(job.evaluate, resolve=True), "executions": runs, "success_rate": float(np.mean([r["success"] for r in runs])) if runs else 0.0,
              "table1": table1(runs) if runs else None}
    return result


def write(run_dir, result: dict) -> Path:
    path = RunDir(run_dir).evaluation
    path.write_text(json.dumps(result, indent=1))
    return path
