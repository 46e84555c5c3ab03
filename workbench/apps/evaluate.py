"""`workbench evaluate [RUN]`: BLEU of every skill's generated sequences (hmm, viterbi, gmr, lwr),
leave-one-part-out and the closed loop, into <run>/evaluation.json (every job of a sweep).

The models are <run>/models/ when `workbench learn` fitted them with the same learn settings and
seed; otherwise they are fitted (and saved there) first."""

from __future__ import annotations

import json
from pathlib import Path

import hydra

from ..config import register
from . import CONF_DIR

register()
EVALUATION = "evaluation.json"


def current_models(run_dir: Path, job) -> dict:
    """models/ if fitted with ``job``'s learn settings and seed, else fitted (and saved) now."""
    from ..learn.skills import load_models, read_index, settings
    from .learn import learn_run

    try:
        index = read_index(run_dir / "models")
        stale = index.get("learn") != settings(job.learn) or index.get("seed") != int(job.seed)
        reason = "fitted with other learn settings or seed"
    except FileNotFoundError:
        stale, reason = True, "missing"
    if stale:
        print(f"  models/ {reason}: fitting them")
        learn_run(run_dir, job)
    return load_models(run_dir / "models")


def closed_loop(run_dir: Path, job, models: dict) -> dict | None:
    n_seeds = int(job.evaluate.closed_loop_seeds)
    if n_seeds <= 0:
        return None
    try:
        from ..amp.closed_loop import run_closed_loop
    except ModuleNotFoundError as exc:
        if exc.name != "workbench.amp.closed_loop":
            raise
        print(f"  closed loop skipped: workbench.amp.closed_loop does not exist yet "
              f"(evaluate.closed_loop_seeds={n_seeds})")
        return None
    return run_closed_loop(run_dir, job, models, n_seeds)


def evaluate_precision(run_dir: Path, job) -> Path:
    """Seed 001: the skill (fitted now if models/skill is missing) executed and Table I measured."""
    from ..eval.precision import VIEWS, evaluate_skill, write
    from ..learn.precision import SKILL_DIR, learn_skill

    if not (Path(run_dir) / SKILL_DIR / "skill.json").exists():
        print("  models/skill missing: fitting it")
        learn_skill(run_dir, job)
    if job.evaluate.attitudes:
        return evaluate_insertion(run_dir, job)
    result = evaluate_skill(run_dir, job)
    path = write(run_dir, result)
    print(f"  executions: success rate {result['success_rate']:.2f}")
    if result["table1"]:
        for view in VIEWS:
            row = result["table1"]["table"][view]
            print(f"  {view:5s} position px rms {row['position_px']['rms']['mean']:.2f} max "
                  f"{row['position_px']['max']['mean']:.2f} final {row['position_px']['final']['mean']:.2f} | "
                  f"direction deg rms {row['direction_deg']['rms']['mean']:.3f} max "
                  f"{row['direction_deg']['max']['mean']:.3f} final {row['direction_deg']['final']['mean']:.3f}")
    return path


def evaluate_insertion(run_dir: Path, job) -> Path:
    """Seed 001's insertion study: every stiffness method under every attitude (Table II)."""
    from omegaconf import OmegaConf

    from ..eval.insertion import PAPER_TABLE2, run_study, table2
    from ..eval.precision import write

    rows = run_study(Path(run_dir), job)
    table = table2(rows)
    path = write(run_dir, {"settings": OmegaConf.to_container(job.evaluate, resolve=True),
                           "insertion": {"runs": rows, "table2": table, "paper": PAPER_TABLE2}})
    for method, by_att in table.items():
        print(f"  {method:17s} " + "  ".join(
            f"{a}: {c['time_steps']['mean']:.0f} steps, {c['max_force_error_mN']['mean']:.1f} mN, "
            f"{c['success_rate']:.0%}" for a, c in by_att.items()))
    return path


def evaluate_run(run_dir: Path, job) -> Path:
    if job.demo.name == "precision":
        return evaluate_precision(run_dir, job)
    from ..amp.segment import run_segments
    from ..eval.amp import METHODS, evaluate

    segments = run_segments(run_dir)
    models = current_models(run_dir, job)
    result = evaluate(segments, job.learn, job.evaluate, int(job.seed), models=models)
    path = Path(run_dir) / EVALUATION
    path.write_text(json.dumps(result, indent=1))  # BLEU kept even if the closed loop fails
    print(f"  {result['bleu']['settings']}")
    for skill, row in result["bleu"]["table"].items():
        print(f"  {skill:10s} " + "  ".join(f"{m} {row[m]:.3f}" for m in METHODS))
    loop = closed_loop(Path(run_dir), job, models)
    if loop is not None:
        result["closed_loop"] = loop
        path.write_text(json.dumps(result, indent=1))
        print(f"  closed loop: success rate {loop.get('success_rate')}")
    return path


@hydra.main(config_path=CONF_DIR, config_name="stage", version_base="1.3")
def main(cfg) -> None:
    from .stage import run_stage

    run_stage(cfg, "evaluate", evaluate_run, "evaluation")


if __name__ == "__main__":
    main()
