"""What a microscope image costs at seed 001's pixel sizes: the precision cell's side view rendered
at its 24 µm object-space pixels (320 x 240, the baseline) and at finer pixels over the same 7.6 x
5.7 mm field (the paper's 3.45 µm sensor pixels behind a 0.7-4.5x microscope: 4.9-0.77 µm at the
object), with TinyRenderer and, where its plugin loads, EGL; with and without the defocus blur;
and supersampled 2x. Median wall time per image over ``--repeat`` renders (one process, one
thread), and its ratio to the baseline measured in the same run.

    .venv/bin/python bench/microscope_pixels.py [--repeat 5] [--pixels 24 12 4.9]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pybullet as p

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.conftest import make_config  # noqa: E402
from workbench.cell import Cell  # noqa: E402

BASE = (320, 240, 24.0)  # the side view's size and its µm per pixel


def time_render(overrides: list[str], repeat: int) -> tuple[float, bool]:
    """Median seconds per side-view image in a precision cell with ``overrides``; whether it drew
    with the renderer asked for."""
    cfg = make_config("cell=precision", *overrides)
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        cam = cell.cameras["side"]
        cam.render(cell.lights)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            cam.render(cell.lights)
            times.append(time.perf_counter() - t)
        egl = cfg.cell.cameras.side.renderer != "egl" or cam.renderer == p.ER_BULLET_HARDWARE_OPENGL
    return float(np.median(times)), egl


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--pixels", type=float, nargs="+", default=[24.0, 12.0, 4.9], help="µm at the object")
    args = ap.parse_args()
    rows, base = [], None
    for um in args.pixels:
        w, h = int(round(BASE[0] * BASE[2] / um)), int(round(BASE[1] * BASE[2] / um))
        size = [f"cell.cameras.side.width={w}", f"cell.cameras.side.height={h}"]
        blur = f"cell.cameras.side.blur_per_mm={2.0 * BASE[2] / um:g}"  # the same blur in mm
        for label, extra in (("tiny", [blur]), ("tiny, no blur", ["cell.cameras.side.blur_per_mm=0"]),
                             ("tiny, supersample 2", [blur, "cell.cameras.side.supersample=2"]),
                             ("egl", [blur, "cell.cameras.side.renderer=egl"])):
            seconds, drawn = time_render(size + extra, args.repeat)
            if base is None:
                base = seconds
            rows.append((um, w, h, label if drawn else label + " (fell back to tiny)", seconds))
    print(f"side view, 7.6 x 5.7 mm field; median of {args.repeat} renders; baseline = "
          f"{BASE[2]:g} µm, tiny, with blur")
    print(f"{'µm/px':>6} {'size':>11} {'renderer':30} {'ms':>8} {'x base':>7}")
    for um, w, h, label, seconds in rows:
        print(f"{um:6.1f} {f'{w}x{h}':>11} {label:30} {1e3 * seconds:8.1f} {seconds / base:7.1f}")


if __name__ == "__main__":
    main()
