"""Seed 001's workflow: what `workbench learn`, `evaluate` and the console run for the precision
experiment (the experiment class, `experiment.py`, imports it on first use)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import OmegaConf

from workbench.experiments.precision.execution import executor_teacher
from workbench.experiments.precision.insertion import PAPER_TABLE2, run_study, table2
from workbench.experiments.precision.insertion_report import insertion_csv, insertion_sweep_blocks
from workbench.experiments.precision.learning import learn_skill
from workbench.experiments.precision.operator import PrecisionOperator
from workbench.experiments.precision.report import precision_section, sweep_blocks
from workbench.experiments.precision.table1 import VIEWS, evaluate_skill, write
from workbench.experiments.precision.teacher import TASKS, PrecisionTeacher
from workbench.experiments.precision.teacher import start_pose as task_start
from workbench.record.rundir import RunDir

__all__ = [  # what the experiment class uses
    "PrecisionOperator", "PrecisionTeacher", "console_operator", "evaluate_run", "executor_teacher", "insertion_csv", "insertion_sweep_blocks", "learn_skill", "precision_section", "start_pose", "sweep_blocks",
]


def evaluate_run(run_dir: Path, job) -> Path:
    """The skill (fitted now if models/skill is missing) executed and Table I measured, or the
    insertion study when ``evaluate.attitudes`` names settings."""
    if not (RunDir(run_dir).skill / "skill.json").exists():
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
                  f"{row['position_px']['max']['mean']:.2f} final {row['position_px']['final']['mean']:.2f} "
                  f"({row['position_um']['rms']['mean']:.1f} µm rms at {row['pixel_um']:.1f} µm/px) | "
                  f"direction deg rms {row['direction_deg']['rms']['mean']:.3f} max "
                  f"{row['direction_deg']['max']['mean']:.3f} final {row['direction_deg']['final']['mean']:.3f}")
    return path


def evaluate_insertion(run_dir: Path, job) -> Path:
    """The insertion study: every stiffness method under every attitude (Table II)."""
    rows = run_study(Path(run_dir), job)
    table = table2(rows)
    path = write(run_dir, {"settings": OmegaConf.to_container(job.evaluate, resolve=True),
                           "insertion": {"runs": rows, "table2": table, "paper": PAPER_TABLE2}})
    for method, by_att in table.items():
        print(f"  {method:17s} " + "  ".join(
            f"{a}: {c['time_steps']['mean']:.0f} steps, {c['max_force_error_mN']['mean']:.1f} mN, "
            f"{c['success_rate']:.0%}" for a, c in by_att.items()))
    return path


def console_operator(cell, cfg, layout, selection, tick, emit, stem: Path):
    return PrecisionOperator(cell, cfg, layout, selection, tick, emit)


def start_pose(cell, cfg, rng) -> None:
    """A console demonstration starts where a scripted one of the task would."""
    if cfg.teleop.start_pose:
        task_start(cell, cfg.precision, TASKS[cfg.precision.task][0], rng, wide=False)
