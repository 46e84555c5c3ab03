"""`workbench report [RUN]`: write <reports_dir>/<experiment>/<run folder>/index.md and a self-contained
index.html (a sweep: <reports_dir>/<experiment>/<sweep folder>/, with each job's report in <job>/)."""

from __future__ import annotations

from pathlib import Path


from workbench.apps import hydra_app
from workbench.experiment import for_run, register_configs
from workbench.record.rundir import RunDir
from workbench.report import build_report, build_sweep_report

register_configs()


@hydra_app("report")
def main(cfg) -> None:
    run = RunDir.find(cfg.run, cfg.recordings_dir, cfg.name)
    experiment = for_run(run.path)
    first = run.jobs()[0] if run.is_sweep else run
    out = Path(cfg.reports_dir) / first.summary().get("experiment", cfg.name) / run.report_folder
    if run.is_sweep:  # one sub-report per job, in <job>/
        page = build_sweep_report(run.path, out, cfg.keyframes, experiment)
    else:
        page = build_report(run.path, out, keyframes=cfg.keyframes, experiment=experiment)
    print(f"report of {run.path}:\n  {page}\n  {page.with_name('index.md')}")


if __name__ == "__main__":
    main()
