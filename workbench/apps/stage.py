"""What `workbench learn` and `workbench evaluate` share: the runs to process and each run's settings.

A run's settings are its recorded ``.hydra/config.yaml`` (merged onto the schema, so runs recorded
before a setting existed get its default); the command line's explicit ``learn.*`` / ``evaluate.*``
overrides win over it.
"""

from __future__ import annotations

import logging
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from workbench.apps.jobs import job_processes
from workbench.errors import ConfigError
from workbench.experiment import structured
from workbench.record.rundir import RunDir

STAGE_GROUPS = ("learn", "evaluate")


def stage_runs(cfg) -> list[Path]:
    """The run directory named by ``cfg`` (run / recordings_dir / name), or every job of a sweep."""
    return [r.path for r in RunDir.find(cfg.run, cfg.recordings_dir, cfg.name).runs()]


def stage_overrides(task_overrides: list[str]) -> list[str]:
    """The keys of the command line's ``learn.*`` / ``evaluate.*`` overrides (``+``/``++`` stripped)."""
    keys = []
    for override in task_overrides:
        key = override.split("=", 1)[0].lstrip("+")
        if "=" in override and key.split(".", 1)[0] in STAGE_GROUPS:
            keys.append(key)
    return keys


def job_config(run_dir: Path, cfg, task_overrides: list[str]) -> DictConfig:
    """The run's recorded config on the schema, with the command line's learn/evaluate overrides
    (their values as ``cfg``, the composed stage config, holds them) applied; ``seed`` from run.json
    when the run has no recorded config."""
    run = RunDir(run_dir)
    recorded = run.config_file
    job = structured()
    if recorded.is_file():
        try:
            job = structured(OmegaConf.load(recorded))
        except Exception as exc:  # omegaconf's errors name the key, not the file
            raise ConfigError(str(recorded), f"does not match the config schema: {exc}") from None
    else:
        job.seed = int(run.summary().get("seed") or 0)
    for key in stage_overrides(task_overrides):
        OmegaConf.update(job, key, OmegaConf.select(cfg, key), merge=True)
    return job


def describe_overrides(task_overrides: list[str]) -> str:
    keys = stage_overrides(task_overrides)
    return ("command-line overrides: " + ", ".join(keys)) if keys else "no command-line learn/evaluate overrides"


def run_stage(cfg, verb: str, work, wrote: str) -> None:
    """``work(run_dir, job)`` on every run ``cfg`` names (each job of a sweep), with the run's own
    settings and the command line's learn/evaluate overrides; prints what it did.

    The application's logging: hmmlearn's per-fit convergence messages (warnings on the structural
    zeros of a left-to-right model) are not shown, its errors are."""
    logging.getLogger("hmmlearn").setLevel(logging.ERROR)
    overrides = list(HydraConfig.get().overrides.task)
    print(describe_overrides(overrides))
    jobs = job_processes(cfg.jobs)
    for run_dir in stage_runs(cfg):
        job = job_config(run_dir, cfg, overrides)
        job.jobs = jobs  # how it runs now, not how the run was recorded
        print(f"{verb} {run_dir} (seed {job.seed}):")
        print(f"{wrote} in {work(run_dir, job)}")
