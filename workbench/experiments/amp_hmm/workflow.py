"""Seed 000's workflow: what `workbench learn`, `evaluate` and the teach pendant run for amp_hmm
(the experiment class, `experiment.py`, imports it on first use)."""

from __future__ import annotations

import json
from pathlib import Path

from workbench.experiments.amp_hmm.closed_loop import run_closed_loop
from workbench.experiments.amp_hmm.demo import AmpDemo
from workbench.experiments.amp_hmm.evaluation import METHODS, evaluate
from workbench.experiments.amp_hmm.pendant import PendantOperator
from workbench.experiments.amp_hmm.report import amp_section, sweep_blocks
from workbench.experiments.amp_hmm.segment import run_segments
from workbench.experiments.amp_hmm.skills import (
    describe,
    fit_skills,
    load_models,
    missing,
    read_index,
    save_models,
    settings,
)
from workbench.record.rundir import RunDir

__all__ = [  # what the experiment class uses
    "AmpDemo", "PendantOperator", "amp_section", "evaluate_run", "learn_run", "pendant", "sweep_blocks",
]


def learn_run(run_dir: Path, job) -> Path:
    """Fit and save one HMM, GMR and LWR model per skill; returns the models directory."""
    segments = run_segments(run_dir)
    models = fit_skills(segments, job.learn, int(job.seed))
    for skill in missing(models):
        print(f"  {skill}: skipped, no successful segment of it in {run_dir}")
    if not models:
        raise SystemExit(f"{run_dir}: no skill has a successful segment; nothing to learn")
    data = describe(segments)
    out = RunDir(run_dir).models
    save_models(models, out, data, seed=int(job.seed), learn=settings(job.learn))
    for skill, by_method in models.items():
        print(f"  {skill}: {data[skill]['segments']} segments of parts {', '.join(data[skill]['parts'])}, "
              f"generated length {data[skill]['length']}, HMM {by_method['hmm'].n_states} states, "
              f"GMR {by_method['gmr'].n_components_} components")
    return out


def current_models(run_dir: Path, job) -> dict:
    """models/ if fitted with ``job``'s learn settings and seed, else fitted (and saved) now."""
    models_dir = RunDir(run_dir).models
    try:
        index = read_index(models_dir)
        stale = index.get("learn") != settings(job.learn) or index.get("seed") != int(job.seed)
        reason = "fitted with other learn settings or seed"
    except FileNotFoundError:
        stale, reason = True, "missing"
    if stale:
        print(f"  models/ {reason}: fitting them")
        learn_run(run_dir, job)
    return load_models(models_dir)


def evaluate_run(run_dir: Path, job) -> Path:
    """BLEU of every skill's generated sequences, leave-one-part-out and the closed loop."""
    segments = run_segments(run_dir)
    models = current_models(run_dir, job)
    result = evaluate(segments, job.learn, job.evaluate, int(job.seed), models=models)
    path = RunDir(run_dir).evaluation
    path.write_text(json.dumps(result, indent=1))  # BLEU kept even if the closed loop fails
    print(f"  {result['bleu']['settings']}")
    for skill, row in result["bleu"]["table"].items():
        print(f"  {skill:10s} " + "  ".join(f"{m} {row[m]:.3f}" for m in METHODS))
    n_seeds = int(job.evaluate.closed_loop_seeds)
    if n_seeds > 0:
        result["closed_loop"] = loop = run_closed_loop(run_dir, job, models, n_seeds)
        path.write_text(json.dumps(result, indent=1))
        if "binding_error" in loop:
            print(f"  closed loop: not run: {loop['binding_error']}")
        else:
            print(f"  closed loop: success rate {loop['success_rate']:.0%} as generated"
                  + (f", {loop['finetuned']['success_rate']:.0%} fine-tuned" if "finetuned" in loop else ""))
    return path


def pendant(cell, cfg, layout, selection, tick, emit, stem: Path):
    return PendantOperator(cell, cfg, layout, selection, tick, emit, RunDir(stem.parent).script(stem.name))
