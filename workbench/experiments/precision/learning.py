"""`workbench learn` for seed 001 runs (demo=precision): segment the recordings by attention
(Algorithm 1), fit one action instance per stage, save the skill (``<run>/models/skill/``)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

from workbench.experiments.precision.action_models import fit_action, save_skill
from workbench.experiments.precision.segments import by_stage, run_segments
from workbench.record.rundir import RunDir


def learn_skill(run_dir, job) -> Path:
    """Fit the skill of one run; returns its directory. Only completed demonstrations count."""
    run_dir = Path(run_dir)
    demos = run_segments(run_dir)
    ok = _completed(run_dir)
    stages = by_stage([segs for segs in demos if not segs or segs[0].demo in ok])
    params = SimpleNamespace(seed=int(job.seed), **{k: getattr(job.learn, k) for k in (
        "ds", "ifds_components", "fcm_components", "coupled_components", "coupled_covariance", "seds_max_iter")})
    actions = [fit_action(i, segs, params) for i, segs in enumerate(stages)]
    out = save_skill(actions, RunDir(run_dir).skill)
    summary = [{"index": a.index, "name": a.name, "action_class": a.action_class, "controllers": a.controllers,
                "demos": a.params["demos"], "target": a.target,
                "stable": None if a.ds is None else a.ds.is_stable(),
                "substeps": None if a.ds is None else a.ds.substeps(),  # certified Euler steps per control step
                "components": None if a.ds is None else a.ds.n_components,
                "learner": None if a.ds is None else type(a.ds).__name__} for a in actions]
    RunDir(run_dir).skill_summary.write_text(json.dumps({"seed": int(job.seed), "actions": summary}, indent=1))
    for a in summary:
        extra = (f", {a['learner']} target {[round(v, 1) for v in a['target']]}, stable {a['stable']} "
                 f"({a['substeps']} certified Euler step(s) per control step)") if a["target"] else ""
        print(f"  action {a['index'] + 1} {a['name']}: {a['action_class']} on {', '.join(a['controllers'])}, "
              f"{len(a['demos'])} demos{extra}")
    return out


def _completed(run_dir: Path) -> set[int]:
    run = RunDir(run_dir).summary()
    return {d["demo"] for d in run["demos"] if d.get("outcome") == "success"}
