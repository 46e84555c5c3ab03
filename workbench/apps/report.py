"""`workbench report [RUN]`: write <out_dir>/<experiment>/index.md and a self-contained index.html."""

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
    if run.is_sweep:  # reports/<experiment>/<sweep dir name>/, one sub-report per job
        name = run.jobs()[0].summary().get("experiment", cfg.name)
        page = build_sweep_report(run.path, Path(cfg.out_dir) / name / run.path.name, cfg.keyframes, experiment)
    else:
        name = run.summary().get("experiment", cfg.name)
        page = build_report(run.path, Path(cfg.out_dir) / name, keyframes=cfg.keyframes, experiment=experiment)
    print(f"report of {run.path}:\n  {page}\n  {page.with_name('index.md')}")


if __name__ == "__main__":
    main()
