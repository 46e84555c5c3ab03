"""What a microscope image costs at seed 001's pixel sizes: the precision cell's side view rendered
at its 24 µm object-space pixels (320 x 240, the baseline) and at finer pixels over the same 7.6 x
5.7 mm field (the paper's 3.45 µm sensor pixels behind a 0.7-4.5x microscope: 4.9-0.77 µm at the
object), with TinyRenderer and, where its plugin loads, EGL; with and without the defocus blur;
and supersampled 2x; and only the two trackers' regions of interest (``Camera.render(window=...)``,
the ROIs ``workbench.vision.objects.tracker`` sets on the sleeve's bottom and the cavity's top at a
1 mm gap, clipped to the image; the fraction of the image they cover is printed). Median wall time
per image over ``--repeat`` renders (one process, one thread), and its ratio to the baseline
measured in the same run.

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
from tests.vision import test_features as scene  # noqa: E402
from workbench.cell import Cell  # noqa: E402
from workbench.vision import objects  # noqa: E402

BASE = (320, 240, 24.0)  # the side view's size and its µm per pixel


def tracker_windows(cell: Cell, cam) -> list[tuple[int, int, int, int]]:
    """The side view's two trackers' ROIs with the sleeve's bottom 1 mm above the cavity's top
    (margins half way to the other end, as ``TwoViews.read`` sets them), clipped to the image."""
    scene.place(cell, scene.home_gap(cell), 0.0, 0.0, 1.0, 0.0, 0.0)
    trackers = [objects.tracker(cam, cell.parts[part], end) for part, end in scene.OBJECTS]
    half = (trackers[1].centre[1] - trackers[0].centre[1]) / 2
    out = []
    for t in trackers:
        t.margin = int(np.clip(half, 3, t.size[1] // 3))
        u0, v0, u1, v1 = t.roi
        out.append((max(0, u0), max(0, v0), min(cam.width, u1), min(cam.height, v1)))
    return out


def time_render(overrides: list[str], repeat: int, windows: bool = False) -> tuple[float, bool, float]:
    """Median seconds per side-view image in a precision cell with ``overrides`` (``windows``: its
    trackers' ROIs only); whether it drew with the renderer asked for; the fraction of the image
    rendered."""
    cfg = make_config("cell=precision", *overrides)
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        cam = cell.cameras["side"]
        boxes = tracker_windows(cell, cam) if windows else [None]
        area = sum((b[2] - b[0]) * (b[3] - b[1]) for b in boxes) / (cam.width * cam.height) if windows else 1.0
        for box in boxes:
            cam.render(cell.lights, window=box)
        times = []
        for _ in range(repeat):
            t = time.perf_counter()
            for box in boxes:
                cam.render(cell.lights, window=box)
            times.append(time.perf_counter() - t)
        egl = cfg.cell.cameras.side.renderer != "egl" or cam.renderer == p.ER_BULLET_HARDWARE_OPENGL
    return float(np.median(times)), egl, area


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
        for label, extra, windows in (("tiny", [blur], False), ("tiny, no blur", ["cell.cameras.side.blur_per_mm=0"], False),
                                      ("tiny, supersample 2", [blur, "cell.cameras.side.supersample=2"], False),
                                      ("egl", [blur, "cell.cameras.side.renderer=egl"], False),
                                      ("tiny, the trackers' 2 windows", [blur], True)):
            seconds, drawn, area = time_render(size + extra, args.repeat, windows)
            if base is None:
                base = seconds
            label = label if drawn else label + " (fell back to tiny)"
            rows.append((um, w, h, label + (f" ({area:.0%} of the image)" if windows else ""), seconds))
    print(f"side view, 7.6 x 5.7 mm field; median of {args.repeat} renders; baseline = "
          f"{BASE[2]:g} µm, tiny, with blur")
    print(f"{'µm/px':>6} {'size':>11} {'renderer':46} {'ms':>8} {'x base':>7}")
    for um, w, h, label, seconds in rows:
        print(f"{um:6.1f} {f'{w}x{h}':>11} {label:46} {1e3 * seconds:8.1f} {seconds / base:7.1f}")


if __name__ == "__main__":
    main()
