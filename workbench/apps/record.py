"""`workbench record`: record cfg.demos scripted demonstrations into the Hydra run directory,
<recordings_dir>/<name>/<time>/ (a sweep's job: <recordings_dir>/<name>/multirun_<time>/<job>/), with
run.json, each demonstration's .mcap and .rrd, and the config Hydra composed (.hydra/)."""

from __future__ import annotations

import sys
from pathlib import Path

from hydra.core.hydra_config import HydraConfig

from workbench.apps import hydra_app
from workbench.apps.jobs import job_processes
from workbench.errors import WorkbenchError
from workbench.experiment import record, register_configs
from workbench.record.rundir import RunDir

register_configs()


@hydra_app("config")
def main(cfg) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    cfg.jobs = job_processes(cfg.jobs)  # 0: this job's share of the cores
    try:
        run = record(cfg, out)
    except WorkbenchError:  # a bad setting found as the run started (a part, a module): leave no run folder
        RunDir(out).discard_if_unrecorded()
        raise
    except KeyboardInterrupt:
        print(f"\ninterrupted: the files in {out} are finalized up to the interrupt", file=sys.stderr)
        raise SystemExit(130)
    ok = sum(d["outcome"] == "success" for d in run["demos"])
    print(f"recorded {len(run['demos'])} demonstrations ({ok} inserted) in {out}")
    for d in run["demos"]:
        print(f"  {d['outcome']:8s} {d['mcap']}")
    first = run["demos"][0]
    lead = "open:"
    if first.get("rrd"):  # record.rerun=false writes no .rrd
        print(f"open: rerun {first['rrd']}   (or: workbench view {first['rrd']})")
        lead = "     "
    print(f"{lead} Foxglove, or any MCAP tool (`mcap info`), on {first['mcap']}")
    print(f"report: workbench report run={out}")


if __name__ == "__main__":
    main()
