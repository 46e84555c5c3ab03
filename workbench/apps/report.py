"""`workbench report [RUN]`: write <out_dir>/<experiment>/index.md and a self-contained index.html."""

from __future__ import annotations

from pathlib import Path

import hydra

from ..config import register
from . import CONF_DIR

register()


@hydra.main(config_path=CONF_DIR, config_name="report", version_base="1.3")
def main(cfg) -> None:
    from ..report import build_report, build_sweep_report, find_run, is_sweep, read_summary
    from ..report.sweep import job_dirs

    run_dir = find_run(cfg.run, cfg.recordings_dir, cfg.name)
    if is_sweep(run_dir):  # reports/<experiment>/<sweep dir name>/, one sub-report per job
        experiment = read_summary(job_dirs(run_dir)[0]).get("experiment", cfg.name)
        page = build_sweep_report(run_dir, Path(cfg.out_dir) / experiment / run_dir.name, cfg.keyframes)
    else:
        experiment = read_summary(run_dir).get("experiment", cfg.name)
        page = build_report(run_dir, Path(cfg.out_dir) / experiment, keyframes=cfg.keyframes)
    print(f"report of {run_dir}:\n  {page}\n  {page.with_name('index.md')}")


if __name__ == "__main__":
    main()
