"""What compacting a recorded .rrd (``workbench.record.rerun_sink.compact``: `rerun rrd optimize`)
gains and costs, on real recorded demonstrations.

Records ``--demos`` demonstrations with ``record.rerun_compact=false`` (the .rrd as the sink writes
it), then compacts a copy of each ``--repeat`` times. Prints per demonstration: physics steps,
chunks and size before and after (chunks counted by Rerun's own reader, ``rr.chunk.RrdReader``,
recording and blueprint stores), `rerun rrd stats`' own check (the recording's chunks against
the lower bound of its 2 MiB target: "effective: N chunks (X×)", 1.0× = nothing left to compact),
the fastest compaction's wall time, and that time against the
demonstration's recording wall time (the cost `workbench record` pays per demo at close).

    .venv/bin/python bench/rrd_compaction.py [--demos 1] [--repeat 3] [--out DIR] [override ...]

Extra positional arguments are Hydra overrides of ``conf/config.yaml`` (``experiment=amp_hmm``).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def compose_config(overrides: list[str]):
    from hydra import compose, initialize_config_dir

    from workbench.experiment import register_configs

    register_configs()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose("config", overrides=overrides)


def chunks(path: Path) -> int:
    """Chunks of every store (recordings and blueprints) in an .rrd, as Rerun reads them."""
    import rerun as rr

    reader = rr.chunk.RrdReader(path)
    return sum(len(reader.stream(store=s).to_chunks()) for s in reader.recordings() + reader.blueprints())


def excess(path: Path) -> str:
    """`rerun rrd stats`' effective chunk count against its lower bound: "29 (1.0x)"."""
    from workbench.record.rerun_sink import rerun_cli

    out = subprocess.run([rerun_cli(), "rrd", "stats", str(path)], capture_output=True, text=True).stdout
    found = re.search(r"effective:\s+([\d,]+) chunks \(([\d.,]+)×\)", out)
    if found:
        return f"{found.group(1)} ({found.group(2)}x)"
    return "no chunk index" if "no chunk index was found" in out else "? (`rerun rrd stats` printed no check)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demos", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", type=Path, default=None, help="keep the run here (default: a temporary folder)")
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args()

    from workbench.experiment import record
    from workbench.record.rerun_sink import compact

    out = args.out or Path(tempfile.mkdtemp(prefix="rrd-compaction-"))
    cfg = compose_config([f"demos={args.demos}", "jobs=1", "record.rerun_compact=false", *args.overrides])
    t0 = time.perf_counter()
    run = record(cfg, out)
    record_s = (time.perf_counter() - t0) / args.demos
    print(f"{cfg.name}: {args.demos} demo(s) recorded in {record_s:.1f} s each (wall), uncompacted; run {out}")
    print("| demo | steps | chunks before | chunks after | chunks ratio | MB before | MB after | size ratio "
          "| rrd stats before | after | compaction s | of the recording's wall time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for summary in run["demos"]:
        rrd = Path(summary["rrd"])
        before, size0, stats0 = chunks(rrd), rrd.stat().st_size, excess(rrd)
        best, work = float("inf"), rrd.with_name(rrd.stem + ".bench.rrd")
        for _ in range(args.repeat):
            shutil.copyfile(rrd, work)
            t0 = time.perf_counter()
            compact(work)
            best = min(best, time.perf_counter() - t0)
        after, size1, stats1 = chunks(work), work.stat().st_size, excess(work)
        print(f"| {summary['demo']} | {summary['steps']} | {before} | {after} | {before / after:.1f}x "
              f"| {size0 / 1e6:.2f} | {size1 / 1e6:.2f} | {size1 / size0:.2f} | {stats0} | {stats1} | {best:.3f} "
              f"| {100 * best / record_s:.1f} % |")
    if args.out is None:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
