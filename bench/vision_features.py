"""Accuracy and speed of ``workbench.vision.features`` on real renders of the precision cell.

Accuracy: ``--poses`` random poses (the scene of ``tests/test_features.py``: sleeve offsets x in
-1.5..+1.1 mm, y in +-1.5 mm, gap between the sleeve's bottom and the cavity's top uniform in
``--gap`` mm, cavity tilts rx, ry uniform in +-1.5 deg); the sleeve's bottom end and the cavity's
top end in the side and mid views as the two-view tracking finds them (``workbench.vision.objects``:
the end faces' centres), each tracker started at the truth displaced by up to 4 px. Then ``--needles`` random positions of the glue needle's tip over the inserted sleeve's
top rim (the glue sub-skill's scene: x in ``--needle-x`` mm from the sleeve's axis, y in +-0.3 mm,
0.15-1.0 mm above its top), tracked as ``workbench.vision.objects`` tracks a thin object (its ROI's
margin half way to the sleeve's top), started up to 2 px off. Errors against ``ground_truth``
plus the renderer's ``RENDER_OFFSET``: u, v (px), θ (deg): rms, max |.|, mean; and how often the
feature was not found.

Speed: median wall time of one ``extract`` (one thread).

    .venv/bin/python bench/vision_features.py [--poses 30] [--needles 30] [--seed 0] [--gap 0.6 2.0]
        [cell overrides, e.g. cell=precision_oblique]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import tests.vision.test_features as scene  # noqa: E402  (the tests' scene, not a copy of it)
from workbench.vision import objects  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--gap", type=float, nargs=2, default=list(scene.GAP), metavar=("MIN", "MAX"))
    ap.add_argument("--needles", type=int, default=30)
    ap.add_argument("overrides", nargs="*", help="config overrides of the cell (e.g. cell.cameras.mid.target=[...])")
    ap.add_argument("--needle-x", type=float, nargs=2, default=list(scene.NEEDLE_X), metavar=("MIN", "MAX"))
    args = ap.parse_args()
    scene.GAP, scene.NEEDLE_X = tuple(args.gap), tuple(args.needle_x)
    rng = np.random.default_rng(args.seed)
    cell = scene.precision_cell(*args.overrides)
    try:
        gap0 = scene.home_gap(cell)
        errors = {(v, p): [] for v in scene.VIEWS for p, _ in scene.OBJECTS}
        missed = dict.fromkeys(errors, 0)
        times = []
        for _ in range(args.poses):
            scene.place(cell, gap0, *scene.random_pose(rng))
            images = scene.render(cell)
            for key, (feature, truth) in scene.measure(cell, images, rng).items():
                if feature is None:
                    missed[key] += 1
                else:
                    errors[key].append(scene.error(feature, truth))
            for view in scene.VIEWS:  # timing: one extraction per object and view
                for part, end in scene.OBJECTS:
                    tracker = objects.tracker(cell.cameras[view], cell.parts[part], end)
                    t = time.perf_counter()
                    tracker.update(images[view])
                    times.append(time.perf_counter() - t)
    finally:
        cell.close()
    if args.needles:
        cell = scene.glue_cell(*args.overrides)
        try:
            for view in scene.VIEWS:
                errors[view, "needle"], missed[view, "needle"] = [], 0
            for _ in range(args.needles):
                scene.place_needle(cell, *scene.random_needle(rng))
                for view, (feature, truth) in scene.measure_needle(cell, scene.render(cell), rng).items():
                    if feature is None:
                        missed[view, "needle"] += 1
                    else:
                        errors[view, "needle"].append(scene.error(feature, truth))
        finally:
            cell.close()
    print(f"cell overrides: {' '.join(args.overrides) or 'none'}")
    print(f"{args.poses} poses, seed {args.seed}, gap {args.gap[0]}-{args.gap[1]} mm; {args.needles} needle "
          f"positions, x {args.needle_x[0]}-{args.needle_x[1]} mm; errors u, v px, θ deg")
    print(f"{'view':5} {'object':7} {'rms u':>6} {'rms v':>6} {'rms θ':>6} {'max u':>6} {'max v':>6} "
          f"{'max θ':>6} {'mean u':>7} {'mean v':>7} {'mean θ':>7} missed")
    for (view, part), e in errors.items():
        e = np.array(e).reshape(-1, 3)
        if len(e) == 0:
            print(f"{view:5} {part:7} (never found)")
            continue
        rms, mx, mean = np.sqrt((e ** 2).mean(0)), np.abs(e).max(0), e.mean(0)
        print(f"{view:5} {part:7} " + " ".join(f"{x:6.2f}" for x in (*rms, *mx))
              + " " + " ".join(f"{x:7.2f}" for x in mean) + f" {missed[view, part]:6d}")
    print(f"extract: median {np.median(times) * 1e3:.1f} ms, max {np.max(times) * 1e3:.1f} ms per call "
          f"({len(times)} calls, ROIs as workbench.vision.objects.tracker sizes them)")


if __name__ == "__main__":
    main()
