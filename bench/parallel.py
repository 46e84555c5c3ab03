"""Wall time of one `workbench record` command run serially (``jobs=1``, the baseline) and with its
demonstrations in parallel worker processes (``jobs=2`` or ``--jobs``), in the same run.

The two are alternated (1, N, N, 1, ...: a load that drifts over the run weighs on both alike)
``--repeat`` times each; each keeps its best wall time. Prints per run the wall time, the CPU
seconds of the command and every process it started (simulation, workers, writers), the load
average when it started; then the speed-up (serial best / parallel best), and whether the two
recorded the same MCAP payloads (they must: tests/record/test_parallel.py).

    .venv/bin/python bench/parallel.py [--jobs 2] [--repeat 1] [override ...]
    # default overrides: experiment=amp_hmm demos=4 record.rerun=false
"""

from __future__ import annotations

import argparse
import hashlib
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

WORKBENCH = Path(sys.executable).with_name("workbench")
DEFAULT = ["experiment=amp_hmm", "demos=4", "record.rerun=false"]


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(overrides: list[str], jobs: int, out: Path) -> tuple[float, float]:
    """(wall s, CPU s) of `workbench record OVERRIDES jobs=JOBS` into ``out``."""
    cpu0, t0 = children_cpu(), time.perf_counter()
    subprocess.run([str(WORKBENCH), "record", *overrides, f"jobs={jobs}", f"hydra.run.dir={out}"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0, children_cpu() - cpu0


def payloads(run_dir: Path) -> str:
    """One hash of every demonstration's messages (time, sequence, data), topic by topic; the run's
    own path, which AMP instructions name (their script), reads the same for every run."""
    from workbench.record.reader import Recording

    h, root = hashlib.sha256(), str(run_dir).encode()
    for mcap in sorted(run_dir.glob("demo_*.mcap")):
        with Recording.open(mcap) as rec:
            for topic in sorted(rec.topics):
                for _, _, msg in rec._reader.iter_messages(topics=[topic]):
                    h.update(topic.encode() + msg.log_time.to_bytes(8, "little") + msg.data.replace(root, b"<run>"))
    return h.hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=2, help="worker processes of the parallel runs")
    parser.add_argument("--repeat", type=int, default=1, help="runs of each (alternated); the best counts")
    parser.add_argument("overrides", nargs="*", help=f"of `workbench record` (default: {' '.join(DEFAULT)})")
    args = parser.parse_args()
    overrides = args.overrides or DEFAULT
    order = [j for k in range(args.repeat) for j in ((1, args.jobs) if k % 2 == 0 else (args.jobs, 1))]
    print(f"workbench record {' '.join(overrides)}; jobs=1 against jobs={args.jobs}, "
          f"{os.cpu_count()} cores, {len(os.sched_getaffinity(0))} available")
    print(f"{'jobs':>4}{'wall s':>9}{'CPU s':>8}{'load 1 min':>12}")
    best: dict[int, float] = {}
    with tempfile.TemporaryDirectory(prefix="bench-parallel-") as tmp:
        hashes = {}
        for i, jobs in enumerate(order):
            out = Path(tmp) / f"{i}_jobs{jobs}"
            load = os.getloadavg()[0]
            wall, cpu = run(overrides, jobs, out)
            best[jobs] = min(best.get(jobs, wall), wall)
            hashes.setdefault(jobs, payloads(out))
            print(f"{jobs:>4}{wall:>9.1f}{cpu:>8.1f}{load:>12.2f}", flush=True)
    print(f"best: jobs=1 {best[1]:.1f} s, jobs={args.jobs} {best[args.jobs]:.1f} s: "
          f"speed-up {best[1] / best[args.jobs]:.2f}x")
    print(f"same payloads: {'yes' if hashes[1] == hashes[args.jobs] else 'NO'}")


if __name__ == "__main__":
    main()
