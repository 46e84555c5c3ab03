"""The insertion study of seed 001 (section VII.B.5, Table II): the learned compliant insertion
executed under each attitude setting with each stiffness modulation method, every run recorded
(``<run>/executions/<method>_<attitude>_NN``), and its figures measured from that recording:

* ``time_steps``: the insertion's control steps (stepping mode: one DS step each);
* ``max_force_error_mN``: the largest |f_i(t) - f_ri(t)| over the run's steps and the three axes,
  f_r being the desired force the action inferred for that step;
* ``success``: the action converged, object 1 ended within ``evaluate.depth_tolerance`` of the
  demonstrated depth, and no force exceeded ``evaluate.force_limit``.
"""

from __future__ import annotations

import copy
import csv
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from workbench.control.stiffness import METHODS
from workbench.errors import ConfigError
from workbench.experiment import structured
from workbench.experiments.precision.execution import executor_teacher
from workbench.experiments.precision.table1 import DEMO_OFFSET
from workbench.record.reader import Recording
from workbench.record.recorder import Take, record_takes
from workbench.record.rundir import RunDir

COLUMNS = ("method", "attitude", "seed", "time_steps", "max_force_error_mN", "success")
# Table II of seed 001: insertion time steps and max force error (mN) per method and attitude
PAPER_TABLE2 = {
    "proposed": {"A": (38, 25.0), "B": (39, 82.9), "C": (34, 53.1), "D": (41, 107.0), "E": (36, 91.5)},
    "stiffness_profile": {"A": (89, 24.5), "B": (111, 49.8), "C": (159, 37.3), "D": (91, 62.4), "E": (108, 77.6)},
    "constant": {"A": (32, 21.7), "B": (34, 196.5), "C": (32, 68.4), "D": (34, 181.4), "E": (31, 115.0)},
}


def insertion_trajectories(recording, segment: int = 0) -> dict:
    """One run's insertion from its recording: per step ξm (µm from the start), f and the desired
    force f_r (mN, NaN before the first reference), Γ and σ_f (mN)."""
    if not isinstance(recording, Recording):
        with Recording.open(recording) as rec:
            return insertion_trajectories(rec, segment)
    rows = sorted((m.payload for m in recording.messages("/demo/state") if m.payload["segment"] == segment),
                  key=lambda r: r["t"])
    if not rows or "f" not in rows[0]:
        raise ValueError(f"{recording.path}: segment {segment} is not a force constrained action")
    nan3 = [float("nan")] * 3
    m = np.array([r["m"] for r in rows]) * 1e6
    return {"m": m - m[0], "f": np.array([r["f"] for r in rows]) * 1e3,
            "f_ref": np.array([r.get("ref_f", nan3) for r in rows]) * 1e3,
            "sigma_f": np.array([r.get("sigma_f", nan3) for r in rows]) * 1e3,
            "gamma": np.array([r.get("gamma", nan3) for r in rows])}


def insertion_metrics(recording, segment: int = 0) -> dict:
    """time_steps, max_force_error_mN and max_force_mN of one run, from its recording."""
    tr = insertion_trajectories(recording, segment)
    error = np.abs(tr["f"] - tr["f_ref"])
    return {"time_steps": len(tr["f"]) - 1,
            "max_force_error_mN": float(np.nanmax(error)) if np.isfinite(error).any() else 0.0,
            "max_force_mN": float(np.abs(tr["f"]).max())}


def succeeded(summary: dict, metrics: dict, depth_mm: float, ev) -> bool:
    return (summary.get("outcome") == "success" and summary.get("height_mm") is not None
            and abs(summary["height_mm"] - depth_mm) <= ev.depth_tolerance and metrics["max_force_mN"] <= ev.force_limit)


def run_study(run_dir: Path, job) -> list[dict]:
    """Every method under every attitude of ``evaluate.attitudes`` (settings in
    ``evaluate.attitude_settings``), ``evaluate.executions`` runs
    each (the same start offsets for every method: demo numbers 1000 + i), recorded ``jobs`` at once."""
    cfg = structured(OmegaConf.to_container(job, resolve=True))
    cfg.demo.skill = str(RunDir(run_dir).skill)
    ev = cfg.evaluate
    unknown = [m for m in ev.stiffness_methods if m not in METHODS]
    if unknown:
        raise ConfigError("evaluate.stiffness_methods", f"got {unknown}, expected some of {', '.join(METHODS)}")
    depth = float(cfg.precision.insert_depth)
    out_dir = RunDir(run_dir).executions
    unknown = [a for a in ev.attitudes if a not in ev.attitude_settings]
    if unknown:
        raise ConfigError("evaluate.attitudes", f"got {unknown}, expected names of evaluate.attitude_settings: "
                          f"{', '.join(ev.attitude_settings)}")
    plan = [(name, list(ev.attitude_settings[name]), method, i) for name in ev.attitudes
            for method in ev.stiffness_methods for i in range(int(ev.executions))]
    RunDir.fresh_recordings(out_dir)  # the settings are checked: a new evaluation's recordings
    takes = []
    for name, setting, method, i in plan:
        run_cfg = copy.deepcopy(cfg)  # each run its own method and attitude (runs may record at once)
        run_cfg.evaluate.stiffness_method, run_cfg.evaluate.attitude = method, setting
        takes.append(Take(run_cfg, DEMO_OFFSET + i, out_dir / f"{method}_{name}_{i:02d}", executor_teacher(run_cfg)))
    rows = []
    summaries = record_takes(takes, int(cfg.jobs), "insertion study", "run")
    for (name, setting, method, i), summary in zip(plan, summaries):
        metrics = insertion_metrics(summary["mcap"])
        rows.append({"method": method, "attitude": name, "seed": int(cfg.seed), "run": i,
                     "setting": setting, "reached": summary.get("start", {}).get("attitude"),
                     **metrics, "success": succeeded(summary, metrics, depth, ev),
                     "height_mm": summary.get("height_mm"), "lateral_um": summary.get("lateral_um"),
                     "mcap": summary["mcap"]})
    return rows


def table2(rows: list[dict]) -> dict:
    """Per method and attitude: mean ± std of time steps and max force error, and the success rate."""
    out: dict = {}
    for r in rows:
        out.setdefault(r["method"], {}).setdefault(r["attitude"], []).append(r)
    return {method: {att: {"runs": len(rs),
                           **{k: {"mean": float(np.mean([r[k] for r in rs])), "std": float(np.std([r[k] for r in rs]))}
                              for k in ("time_steps", "max_force_error_mN")},
                           "success_rate": float(np.mean([r["success"] for r in rs]))}
                     for att, rs in by_att.items()}
            for method, by_att in out.items()}


def write_csv(rows: list[dict], path: Path) -> Path:
    """``insertion.csv``: one line per run, COLUMNS."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({**r, "max_force_error_mN": f"{r['max_force_error_mN']:.3f}", "success": int(bool(r["success"]))})
    return path
