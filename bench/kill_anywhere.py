"""SIGKILL of `workbench record` (the recorder and its writer process at once) at random moments.

Records one uninterrupted reference run (``--demos`` short pick_insert demonstrations, seed
``--seed``: the approach phase runs out after 1 s of simulation, every topic recorded in 16 kB
chunks), then ``--kills`` runs of the same seed, each killed at a moment drawn with ``--rng``:
start-up (the recorder's CPU seconds), writer start (the writer's), mid-demo (a fraction of a
demonstration's bytes on disk), between demos (run.json's entries), finalization (the last file's
summary begun, or the last file complete with its .rrd closing). After each kill every file is
checked (tests/record/kill_checks.py): a complete .mcap holds the reference's /joint_states, a
torn one (or a complete one with a torn .rrd) is recovered by ``workbench.record.recover.recover``
and must open, hold a prefix of the reference's /joint_states and every message of every chunk
that was complete on disk, and its rebuilt .rrd every recovered step.

Prints one line per kill (the moment, what the run had done, each file's state) and the count of
kills whose files all passed; exits 1 if any failed.

    .venv/bin/python bench/kill_anywhere.py [--kills 20] [--demos 2] [--seed 3] [--rng 0]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.record.kill_checks import check_killed_run, draw_moments, kill_at, record_reference  # noqa: E402


def state_of(line: str) -> str:
    """A file's state in a line of ``check_killed_run``, without its figures."""
    text = line.split(": ", 1)[-1]
    return "recovered" if text.startswith("recovered") else text.split(",")[0].split(" (")[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--demos", type=int, default=2)
    ap.add_argument("--seed", type=int, default=3, help="the recording's seed")
    ap.add_argument("--rng", type=int, default=0, help="seed of the kill moments")
    args = ap.parse_args()
    t0 = time.monotonic()
    failed, states = 0, Counter()
    with tempfile.TemporaryDirectory(prefix="kill_anywhere_") as tmp:
        ref = record_reference(Path(tmp) / "reference", args.demos, args.seed)
        print(f"reference: {args.demos} demonstrations, seed {args.seed} ({time.monotonic() - t0:.0f} s)")
        moments = draw_moments(np.random.default_rng(args.rng), args.kills, args.demos)
        for i, moment in enumerate(moments):
            run_dir = Path(tmp) / f"kill_{i:02d}"
            seen = kill_at(moment, run_dir, ref, args.demos, args.seed)
            try:
                lines = check_killed_run(run_dir, ref)
                verdict = "ok"
            except AssertionError as exc:
                lines, verdict = [str(exc)], "FAILED"
                failed += 1
            for line in lines:
                states[state_of(line)] += 1
            print(f"{i:2d} {verdict:6s} {moment}: {seen}")
            for line in lines:
                print(f"          {line}")
    print(f"\n{args.kills - failed}/{args.kills} kills left files that open after recover, each a prefix of the "
          f"reference with every complete chunk ({time.monotonic() - t0:.0f} s)")
    print("files: " + ", ".join(f"{n} {s}" for s, n in states.most_common()))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
