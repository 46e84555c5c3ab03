"""CPU the writer process spends per recorded second, sink by sink.

Records one demonstration of each experiment named (MCAP only), then replays its messages, in
recorded order, into each sink alone in this process and measures the CPU time that takes (every
thread of the process, so the Rerun SDK's own encoder and compressor threads count):

- ``mcap``: the MCAP sink (the baseline, measured in the same run);
- ``rerun``: the Rerun sink (.rrd);
- images are decoded payloads as the writer gets them after encoding (JPEG/PNG bytes), so image
  encoding is not in either figure (it is ~1.5 % of the writer: issue 16).

Prints per experiment: messages, simulated seconds, CPU seconds of each sink, the Rerun sink's
share of a core at real time (CPU s per simulated s), its ratio to the MCAP sink, and the chunks
the .rrd holds (fewer is better for the viewer: `rerun rrd stats`).

    .venv/bin/python bench/writer.py [--experiments pick_insert amp_hmm precision_align] [--repeat 3]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKBENCH = Path(sys.executable).with_name("workbench")


def record(experiment: str, out: Path) -> Path:
    """Demo 0 of ``experiment``, seed 0, recorded into ``out`` (kept there: a second run reuses it)."""
    if (out / "demo_000.mcap").exists():
        return out / "demo_000.mcap"
    subprocess.run([str(WORKBENCH), "record", f"experiment={experiment}", "demos=1", "seed=0",
                    "record.rerun=false", f"hydra.run.dir={out}"], check=True, capture_output=True)
    return out / "demo_000.mcap"


def messages(path: Path) -> list:
    from workbench.record.reader import Recording

    with Recording.open(path) as rec:
        out = [m for topic in rec.topics for m in rec.messages(topic)]
        duration = rec.duration
    out.sort(key=lambda m: (m.step, m.time))
    return out, duration


def replay(make_sink, msgs) -> float:
    """CPU seconds to write ``msgs`` into a new sink and close it."""
    sink = make_sink()
    t0 = time.process_time()
    for m in msgs:
        sink.write(m.topic, int(round(m.time * 1e9)), m.step, m.payload)
    sink.close()
    return time.process_time() - t0


def chunks(rrd: Path) -> int:
    import rerun as rr

    return len(list(rr.chunk.RrdReader(rrd).stream().to_chunks()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiments", nargs="+", default=["pick_insert", "amp_hmm", "precision_align"])
    parser.add_argument("--repeat", type=int, default=3, help="replays per sink; the fastest counts")
    parser.add_argument("--work", type=Path, help="where the demonstrations are recorded (reused); default: a temp dir")
    args = parser.parse_args()

    from workbench.record.mcap_sink import McapSink
    from workbench.record.rerun_sink import RerunSink

    print(f"{'experiment':<18}{'messages':>9}{'sim s':>8}{'mcap CPU s':>12}{'rerun CPU s':>13}"
          f"{'rerun/sim s':>12}{'rerun/mcap':>11}{'rrd chunks':>11}")
    with tempfile.TemporaryDirectory(prefix="bench-writer-") as tmp:
        for exp in args.experiments:
            work = (args.work or Path(tmp)) / exp
            msgs, duration = messages(record(exp, work))
            cams = sorted({m.topic.split("/")[2] for m in msgs if m.topic.endswith("/image")})
            sensors = sorted({m.topic.split("/")[2] for m in msgs
                              if m.topic.startswith("/wrench/") and m.topic.count("/") == 2})
            mcap = min(replay(lambda: McapSink(work / "replay.mcap", {}, ""), msgs) for _ in range(args.repeat))
            rrd = work / "replay.rrd"
            # the sink writing, as before compaction on close (bench/rrd_compaction.py measures that)
            rerun = min(replay(lambda: RerunSink(rrd, "bench", cams, sensors, compact=False), msgs)
                        for _ in range(args.repeat))
            print(f"{exp:<18}{len(msgs):>9}{duration:>8.1f}{mcap:>12.2f}{rerun:>13.2f}"
                  f"{rerun / duration:>12.3f}{rerun / mcap:>10.1f}x{chunks(rrd):>11}")


if __name__ == "__main__":
    main()
