"""How many processes a job's `jobs=0` means: the cores available, shared among the jobs that run
at once on this machine, so a sweep does not start jobs × cores simulations on the cores.

* a `--multirun` job of the joblib launcher: ``hydra.launcher.n_jobs`` jobs run at once (-1 = the
  cores, joblib's convention), so each gets ``cores // n_jobs`` (at least 1);
* of submitit's local launcher: every job starts at once, so each gets 1;
* of the basic launcher (one job after another) or SLURM (each job its own allocation, which
  ``os.sched_getaffinity`` reflects): the cores;
* `workbench reproduce` passes ``jobs=`` explicitly to the stages it runs (its lanes' share).
"""

from __future__ import annotations

from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode

from workbench.parallel import cores, resolve_jobs


def launcher_lanes() -> int:
    """Jobs of this Hydra sweep that run at once on this machine (1 outside a sweep)."""
    if not HydraConfig.initialized():
        return 1
    hydra = HydraConfig.get()
    if hydra.mode != RunMode.MULTIRUN:
        return 1
    target = str(hydra.launcher.get("_target_", ""))
    if target.endswith("JoblibLauncher"):
        n = hydra.launcher.get("n_jobs") or 1
        return max(1, cores() + 1 + n if n < 0 else n)
    if target.endswith("submitit_launcher.LocalLauncher"):
        return cores()
    return 1


def job_processes(jobs: int) -> int:
    """``jobs`` (the config's) as a number of processes for this job: 0 = its share of the cores."""
    if jobs != 0:
        return resolve_jobs(jobs)
    return max(1, cores() // launcher_lanes())
