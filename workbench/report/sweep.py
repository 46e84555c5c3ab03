"""A `--multirun` sweep as one report: every job's own report, plus a table of the jobs and the
mean ± std over seeds of each swept setting (the sweep's other overrides)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from workbench.record.rundir import RunDir
from workbench.report import document
from workbench.report.build import build_report
from workbench.report.document import Heading, Para, Table
from workbench.report.format import mean_std, num

METRICS = (  # (label, run.json key, scale)
    ("lateral error [µm]", "lateral_error_m", 1e6),
    ("insertion depth [mm]", "depth_m", 1e3),
    ("contact force [N]", "contact_force_n", 1.0),
)


def job_dirs(sweep_dir: Path) -> list[Path]:
    return [job.path for job in RunDir(sweep_dir).jobs()]


def job_stats(job_dir: Path) -> dict:
    demos = RunDir(job_dir).summary().get("demos", [])
    stats = {"demos": len(demos), "success": float(np.mean([d.get("outcome") == "success" for d in demos]))
             if demos else 0.0}
    for _, key, scale in METRICS:
        values = [d[key] * scale for d in demos if d.get(key) is not None]
        stats[key] = float(np.mean(values)) if values else None
    return stats


def swept(jobs: list[Path]) -> tuple[dict[Path, list[str]], list[str]]:
    """Per job the overrides that vary across the sweep, and the overrides every job shares."""
    per_job = {job: RunDir(job).overrides() for job in jobs}
    common = [o for o in per_job[jobs[0]] if all(o in v for v in per_job.values())]
    return {job: [o for o in v if o not in common] for job, v in per_job.items()}, common


def sweep_blocks(sweep_dir: Path, experiment=None) -> list:
    jobs = job_dirs(sweep_dir)
    stats = {job: job_stats(job) for job in jobs}
    varying, common = swept(jobs)
    name = RunDir(jobs[0]).summary().get("experiment", sweep_dir.parent.name)
    blocks = [Heading(f"{name}: sweep report", 1),
              Para(f"Sweep directory `{sweep_dir.resolve()}`: {len(jobs)} jobs. Each job's own report is "
                   f"in `<job>/index.html` beside this page."),
              Para("Overrides of every job: " + (" ".join(f"`{o}`" for o in common) or "none") + ".")]
    rows = [[f"[{job.name}]({job.name}/index.md)", " ".join(f"`{o}`" for o in varying[job]) or "-",
             str(stats[job]["demos"]), f"{100 * stats[job]['success']:.0f} %",
             *[num(stats[job][key]) for _, key, _ in METRICS]] for job in jobs]
    blocks += [Heading("Jobs"), Table(["job", "swept overrides", "demos", "inserted", *[m[0] for m in METRICS]], rows)]
    groups: dict[str, list[Path]] = defaultdict(list)
    for job in jobs:
        setting = [o for o in varying[job] if not o.startswith("seed=")]
        groups[" ".join(setting) or "(all jobs)"].append(job)
    agg = [[f"`{setting}`" if setting != "(all jobs)" else setting, str(len(members)),
            mean_std([100 * stats[j]["success"] for j in members]),
            *[mean_std([stats[j][key] for j in members]) for _, key, _ in METRICS]]
           for setting, members in groups.items()]
    blocks += [Heading("Aggregate over seeds"),
               Para("Mean ± sample standard deviation over the jobs of each setting (the swept overrides "
                    "other than `seed`) of each job's mean over its demonstrations."),
               Table(["setting", "jobs", "inserted [%]", *[m[0] for m in METRICS]], agg)]
    for section in experiment.sweep_sections() if experiment else ():
        blocks += section(groups)
    return blocks


def build_sweep_report(sweep_dir: Path, out_dir: Path, keyframes: int = 6, experiment=None) -> Path:
    """Every job's report under ``out_dir``/<job>/, and the sweep's index.md / index.html;
    ``experiment`` adds its sweep sections and files."""
    out_dir = Path(out_dir)
    jobs = job_dirs(sweep_dir)
    for job in jobs:
        build_report(job, out_dir / job.name, keyframes=keyframes, experiment=experiment)
    page, _ = document.write(sweep_blocks(Path(sweep_dir), experiment), out_dir)
    if experiment is not None:
        experiment.report_files(jobs, out_dir)  # e.g. every job's insertion study runs
    return page
