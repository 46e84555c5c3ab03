"""A long session: ``--demos`` (200) demonstrations recorded in one run, memory and speed from the
first to the last.

The recording is the real one of `workbench record` (``record_run`` in this process, ``jobs=1``:
one recorder and its writer process, replaced when worn: ``Writer.renewed``), of the cheapest
demonstration that is still whole: pick_insert with ``demo.phase_timeout=0.3``, so each one runs
0.3 s of simulation (300 physics steps, both cameras, every topic, .mcap and .rrd) and ends
``failed`` when its approach phase runs out. Prints the resident memory (RSS) of the recorder
(this process) and of the writer process after the first demonstration, after the first 10 %, at
the end and the largest after the first 10 %; the throughput (demonstrations per second, wall
time) of the first 10 % after demo 1 and of the last 10 %, and their CPU seconds (recorder and
writer) per demonstration, which other processes' load on a shared machine leaves alone. Goals:
RSS growth from the first 10 % to the end <= 10 %, the last 10 %'s throughput within 10 % of the
first's. ``--tracemalloc`` also lists the recorder's Python allocations that grew the most
between the first 10 % and the end.

    .venv/bin/python bench/soak.py [--demos 200] [--phase-timeout 0.3] [--tracemalloc] [override ...]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import psutil

sys.path.insert(0, str(Path(__file__).resolve().parent))
from record_throughput import compose_config  # noqa: E402

MB = 1 << 20


def writer_of(me: psutil.Process) -> psutil.Process | None:
    """The recording writer process (a spawned multiprocessing child of this one)."""
    for child in me.children():
        if any("spawn_main" in part for part in child.cmdline()):
            return child
    return None


def cpu(proc: psutil.Process) -> float:
    t = proc.cpu_times()
    return t.user + t.system


def cpu_per_demo(marks, a: int, b: int) -> float:
    """CPU seconds of the recorder and its writer processes per demonstration, marks a..b (a
    replaced writer's CPU counts from its start: its start-up is the cost of replacing it)."""
    total = marks[b][4] - marks[a][4]
    for prev, mark in zip(marks[a:b], marks[a + 1:b + 1]):
        total += mark[5] - (prev[5] if mark[3] == prev[3] else 0.0)
    return total / (b - a)


def main() -> int:
    from workbench.experiment import teacher_for
    from workbench.record.recorder import record_run

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--demos", type=int, default=200)
    ap.add_argument("--phase-timeout", type=float, default=0.3, help="s of simulation each demonstration runs")
    ap.add_argument("--tracemalloc", action="store_true")
    ap.add_argument("overrides", nargs="*", help="more config overrides (e.g. record.rerun=false)")
    args = ap.parse_args()
    cfg = compose_config([f"demos={args.demos}", "seed=0", "jobs=1", f"demo.phase_timeout={args.phase_timeout}",
                          *args.overrides])
    me = psutil.Process()
    tenth = max(1, args.demos // 10)
    marks: list[tuple[float, int, int, int]] = []  # per demonstration: wall time, RSS recorder, RSS writer, its pid
    snapshots = {}

    def done(i: int, summary: dict) -> None:
        writer = writer_of(me)  # the one that wrote this demonstration (a worn one is replaced before the next)
        marks.append((time.perf_counter(), me.memory_info().rss, writer.memory_info().rss, writer.pid,
                      cpu(me), cpu(writer)))
        if args.tracemalloc and len(marks) in (tenth, args.demos):
            snapshots[len(marks)] = tracemalloc.take_snapshot()

    if args.tracemalloc:
        tracemalloc.start(10)
    with tempfile.TemporaryDirectory(prefix="soak_") as tmp:
        t0 = time.perf_counter()
        run = record_run(cfg, Path(tmp) / "run", teacher_for(cfg), done)
        wall = time.perf_counter() - t0
        size = sum(p.stat().st_size for p in (Path(tmp) / "run").glob("demo_*"))
    n = len(run["demos"])
    steps = sorted({d["steps"] for d in run["demos"]})
    print(f"{n} demonstrations of pick_insert (phase_timeout {args.phase_timeout} s: {steps[0]}-{steps[-1]} steps "
          f"each, outcomes {sorted({d['outcome'] for d in run['demos']})}) in {wall:.0f} s, "
          f"{size / MB:.0f} MB of .mcap and .rrd, {len({m[3] for m in marks})} writer processes in turn")
    print(f"\n| | after demo 1 | after 10 % (demo {tenth}) | end (demo {n}) | largest | growth from 10 % (end; largest) "
          f"| goal |")
    print("|---|---|---|---|---|---|---|")
    ok = True
    for name, col in (("RSS recorder (MB)", 1), ("RSS writer (MB)", 2)):
        first, at_tenth, end = marks[0][col], marks[tenth - 1][col], marks[-1][col]
        top = max(m[col] for m in marks[tenth - 1:])
        growth, worst = end / at_tenth - 1, top / at_tenth - 1
        ok &= growth <= 0.10
        print(f"| {name} | {first / MB:.1f} | {at_tenth / MB:.1f} | {end / MB:.1f} | {top / MB:.1f} | {growth:+.1%}; "
              f"{worst:+.1%} | {'met' if growth <= 0.10 else 'NOT met'} (end <= +10 %) |")
    ends = [m[0] for m in marks]  # the first 10 % from the end of demo 1 (the writer's start-up aside)
    head = tenth / (ends[tenth] - ends[0])
    tail = tenth / (ends[-1] - ends[-1 - tenth])
    ratio = tail / head
    ok &= abs(ratio - 1) <= 0.10
    print(f"\nthroughput: first 10 % {head:.3f} demos/s, last 10 % {tail:.3f} demos/s: last / first {ratio:.3f} "
          f"({'met' if abs(ratio - 1) <= 0.10 else 'NOT met'}: within 10 %)")
    first_cpu, last_cpu = cpu_per_demo(marks, 0, tenth), cpu_per_demo(marks, n - 1 - tenth, n - 1)
    print(f"CPU s per demonstration (recorder + writer; what other processes' load leaves alone): first 10 % "
          f"{first_cpu:.3f}, last 10 % {last_cpu:.3f}: last / first {last_cpu / first_cpu:.3f}")
    if args.tracemalloc:
        print(f"\nthe recorder's Python allocations that grew most from demo {tenth} to demo {n}:")
        for stat in snapshots[n].compare_to(snapshots[tenth], "lineno")[:10]:
            print(f"  {stat}")
    print(f"\ngoals: {'every one met' if ok else 'NOT all met (see above)'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
