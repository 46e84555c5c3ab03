"""Throughput of the recorder against the bare simulation loop it wraps.

(a) bare loop: the cell stepped by the scripted teacher, each camera rendered at its rate, nothing
    recorded (tick = cell.step() + render the due cameras);
(b) ``record_run`` with both sinks (MCAP + Rerun), same config, seed and number of demos.

Prints steps/s of both, the ratio b/a (goal >= 0.9), MB/s written by (b), and bytes per camera
frame raw (H*W*3) against encoded (mean CompressedImage payload read back from the MCAP file).

    .venv/bin/python bench/record_throughput.py --demos 4 --seed 0 [--repeat 2] [--out DIR] [override ...]

Extra positional arguments are Hydra overrides of ``conf/config.yaml`` (``cell.cameras.closeup.rate=30``).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

CONF_DIR = str(Path(__file__).resolve().parents[1] / "conf")


def compose_config(overrides: list[str]):
    from hydra import compose, initialize_config_dir

    from workbench.experiment import register_configs

    register_configs()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose("config", overrides=overrides)


def bare_loop(cfg) -> tuple[int, float, dict[str, int]]:
    """Run cfg.demos demos with rendering but no recording; (steps, wall s, frames per camera)."""
    from workbench.cell import Cell
    from workbench.errors import DemoFailed
    from workbench.experiment import for_config
    from workbench.record.recorder import _period

    seed = int(cfg.seed)
    steps, frames, wall = 0, {}, 0.0
    scratch = Path(tempfile.mkdtemp(prefix="bare-loop-"))  # where an AMP teacher writes its scripts
    for demo in range(int(cfg.demos)):
        # the same seeds as record_demo, so both loops run the same demonstrations
        t0 = time.perf_counter()
        cell_cfg, make_teacher = for_config(cfg).teacher(cfg, demo)
        cell = Cell(cfg.physics, cell_cfg, seed=int(np.random.default_rng([seed, demo]).integers(2**31)))
        try:
            teacher = make_teacher(cell, np.random.default_rng([seed, demo, 1]), scratch / f"demo_{demo:03d}")
            every = {n: _period(c.cfg.rate, cell.dt, f"cell.cameras.{n}.rate") for n, c in cell.cameras.items()}
            for name in every:
                frames.setdefault(name, 0)

            def render_due():
                step = cell.step_count
                for name, period in every.items():
                    if step % period == 0:
                        cell.cameras[name].render(cell.lights)
                        frames[name] += 1

            def tick():
                cell.step()
                render_due()

            render_due()  # step 0, as the recorder samples before the first tick
            try:
                teacher.run(tick, lambda name: None, lambda topic, payload: None)
            except DemoFailed:
                pass
            steps += cell.step_count
        finally:
            cell.close()
        wall += time.perf_counter() - t0
    return steps, wall, frames


def recorded_loop(cfg, out: Path) -> tuple[int, float, dict]:
    from workbench.experiment import record as record_run

    t0 = time.perf_counter()
    run = record_run(cfg, out)
    wall = time.perf_counter() - t0
    return sum(d["steps"] for d in run["demos"]), wall, run


def frame_sizes(run: dict, cameras) -> dict[str, tuple[int, float, int]]:
    """camera -> (raw bytes per frame, mean encoded payload bytes, frames) over every demo."""
    from workbench.record.reader import Recording

    out = {}
    for name, cam in cameras.items():  # config nodes: width, height
        sizes = []
        for d in run["demos"]:
            with Recording.open(d["mcap"]) as rec:
                sizes += [len(m.payload["data"]) for m in rec.messages(f"/camera/{name}/image")]
        out[name] = (int(cam.height) * int(cam.width) * 3, float(np.mean(sizes)) if sizes else 0.0, len(sizes))
    return out


def table(rows: list[tuple[str, ...]]) -> str:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for k, r in enumerate(rows):
        lines.append("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--demos", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="where (b) records (default: a temp dir)")
    ap.add_argument("--repeat", type=int, default=2,
                    help="run (a) and (b) alternately this often and keep each one's best wall time")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides of conf/config.yaml")
    args = ap.parse_args()

    cfg = compose_config([f"demos={args.demos}", f"seed={args.seed}", "record.mcap=true", "record.rerun=true",
                          *args.overrides])
    tmp = None
    if args.out is None:
        tmp = tempfile.TemporaryDirectory(prefix="workbench-bench-")
        out = Path(tmp.name)
    else:
        out = args.out
    try:
        a_walls, b_walls = [], []
        for i in range(max(1, args.repeat)):  # alternate, so background load hits both alike
            a_steps, wall, a_frames = bare_loop(cfg)
            a_walls.append(wall)
            b_steps, wall, run = recorded_loop(cfg, out / f"try{i}")
            b_walls.append(wall)
        a_wall, b_wall = min(a_walls), min(b_walls)
        files = [Path(d[k]) for d in run["demos"] for k in ("mcap", "rrd") if d.get(k)]
        written = sum(f.stat().st_size for f in files)
        mcap_bytes = sum(f.stat().st_size for f in files if f.suffix == ".mcap")
        cameras = cfg.cell.cameras
        sizes = frame_sizes(run, cameras)
        encodings = {n: c.encoding for n, c in cameras.items()}
        rates = {n: float(c.rate) for n, c in cameras.items()}

        a_rate, b_rate = a_steps / a_wall, b_steps / b_wall
        sim_s = b_steps * float(cfg.physics.dt)
        print()
        print(f"record throughput: {cfg.name}, seed {args.seed}, {args.demos} demos, "
              f"physics dt {float(cfg.physics.dt) * 1e3:g} ms, {sim_s:.1f} s of sim time")
        outcomes = ", ".join(d["outcome"] for d in run["demos"])
        print("wall s of every try: (a) " + ", ".join(f"{w:.2f}" for w in a_walls)
              + "; (b) " + ", ".join(f"{w:.2f}" for w in b_walls) + "  (best of each below)")
        print(f"outcomes (b): {outcomes}" + ("" if a_steps == b_steps else
                                            f"   NOTE: step counts differ (a {a_steps}, b {b_steps})"))
        print()
        print(table([
            ("loop", "steps", "wall s", "steps/s", "x realtime"),
            ("(a) bare: step + render", f"{a_steps}", f"{a_wall:.2f}", f"{a_rate:.0f}",
             f"{a_rate * float(cfg.physics.dt):.2f}"),
            ("(b) record_run: MCAP + Rerun", f"{b_steps}", f"{b_wall:.2f}", f"{b_rate:.0f}",
             f"{b_rate * float(cfg.physics.dt):.2f}"),
        ]))
        print()
        ratio = b_rate / a_rate
        print(table([
            ("figure", "value"),
            ("ratio b/a (goal >= 0.90)", f"{ratio:.3f} {'ok' if ratio >= 0.9 else 'BELOW GOAL'}"),
            ("written .mcap + .rrd", f"{written / 1e6:.2f} MB (mcap {mcap_bytes / 1e6:.2f}, "
                                     f"rrd {(written - mcap_bytes) / 1e6:.2f})"),
            ("write rate (size / wall b)", f"{written / 1e6 / b_wall:.3f} MB/s"),
        ]))
        print()
        rows = [("camera", "W x H", "rate Hz", "encoding", "frames", "raw B/frame", "encoded B/frame", "raw/enc")]
        for name, (raw, enc, n) in sizes.items():
            size = f"{cameras[name].width}x{cameras[name].height}"
            rows.append((name, size, f"{rates[name]:g}", encodings[name], f"{n}", f"{raw}", f"{enc:.0f}",
                         f"{raw / enc:.1f}x" if enc else "-"))
        print(table(rows))
        if a_frames and any(a_frames[n] != sizes[n][2] for n in a_frames):
            print(f"NOTE: frames rendered by (a) {a_frames} differ from frames recorded by (b)")
        if args.out is not None:
            print(f"\nrecordings in {out}")
    finally:
        if tmp is not None:
            tmp.cleanup()


if __name__ == "__main__":
    main()
