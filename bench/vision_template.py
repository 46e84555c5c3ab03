"""Accuracy and speed of ``workbench.vision.template`` on real PyBullet renders.

Accuracy: the test scene of ``tests/test_vision.py`` (a 16 x 16 mm box-shaped part of the given
thickness under a camera 250 mm above the table, 240 x 240 px, fov 25 deg: 0.46 mm/px), the
template taught at (0, 0), yaw 0; then ``--poses`` random poses (x, y uniform in +-25 mm, yaw in
+-40 deg), each found by ``tray_pose``. Errors against the simulator: image position of the top
face's centre (px), world position (mm), yaw (deg): rms, max |.|, mean.

Speed: one ``find`` on a 320 x 240 render, 48 px circular template, +-45 deg at a 1 deg step,
coarse-to-fine against the exhaustive scan (median wall time of ``--repeat`` calls, one thread
as OpenCV uses it by default on this machine).

    .venv/bin/python bench/vision_template.py [--poses 20] [--thickness 2 20] [--noise 0] [--repeat 20]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.conftest import make_config  # noqa: E402  (the tests' scene, not a copy of it)
from tests.test_vision import HEIGHT, looking, plate, truth, vision_cell  # noqa: E402
from workbench.vision.template import Template, find, tray_pose  # noqa: E402


def accuracy(physics, thickness: float, poses: int, noise: float, seed: int) -> None:
    cam_cfg = dict(looking((0, 0, HEIGHT), (0, 0, 0)), noise_std=noise)
    with vision_cell(physics, {"top": cam_cfg}, {"part": plate(thickness=thickness)}) as cell:
        cam, part = cell.cameras["top"], cell.parts["part"]
        template = Template.cut(cam.render(cell.lights), cam.project(np.array([[0, 0, part.top]]))[0], 48)
        rng = np.random.default_rng(seed)
        rows, times, missed = [], [], 0
        for _ in range(poses):
            part.place(rng.uniform(-25, 25, 2), rng.uniform(-40, 40))
            cell.reset_clock()
            uv, xy, yaw = truth(cell)
            image = cam.render(cell.lights)
            t0 = time.perf_counter()
            pose = tray_pose(image, template, cam.K, cam.world_to_cam, part.top)
            times.append(time.perf_counter() - t0)
            if pose is None:
                missed += 1
                continue
            rows.append((pose["u"] - uv[0], pose["v"] - uv[1], pose["x_mm"] - xy[0], pose["y_mm"] - xy[1],
                         pose["yaw_deg"] - yaw, pose["score"]))
        mm_px = (HEIGHT - part.top) / cam.K[0, 0]
    e = np.array(rows)
    print(f"\nthickness {thickness} mm, noise {noise} gray levels, {poses} poses ({missed} not found), "
          f"{mm_px:.3f} mm/px, min score {e[:, 5].min():.3f}, tray_pose {1e3 * np.median(times):.1f} ms (240x240)")
    print(f"{'':6}{'u px':>8}{'v px':>8}{'x mm':>8}{'y mm':>8}{'yaw deg':>9}")
    for name, values in (("rms", np.sqrt((e[:, :5] ** 2).mean(0))), ("max", np.abs(e[:, :5]).max(0)),
                         ("mean", e[:, :5].mean(0))):
        print(f"{name:6}" + "".join(f"{v:8.3f}" for v in values[:4]) + f"{values[4]:9.3f}")


def speed(physics, repeat: int) -> None:
    cam_cfg = dict(looking((0, 0, HEIGHT), (0, 0, 0)), width=320, height=240)
    with vision_cell(physics, {"top": cam_cfg}, {"part": plate()}) as cell:
        cam, part = cell.cameras["top"], cell.parts["part"]
        for circular in (True, False):
            template = Template.cut(cam.render(cell.lights), cam.project(np.array([[0, 0, part.top]]))[0], 48,
                                    circular=circular)
            part.place((11.0, -6.0), 23.4)
            cell.reset_clock()
            image = cam.render(cell.lights)
            out = {}
            for fast in (False, True):
                find(image, template, coarse_to_fine=fast)
                t = []
                for _ in range(repeat):
                    t0 = time.perf_counter()
                    out[fast] = find(image, template, coarse_to_fine=fast)
                    t.append(time.perf_counter() - t0)
                out[fast, "ms"] = 1e3 * np.median(t)
            diff = max(abs(getattr(out[True], k) - getattr(out[False], k)) for k in ("u", "v", "angle_deg"))
            print(f"320x240, 48 px {'circular' if circular else 'square'} template, +-45 deg step 1: exhaustive "
                  f"{out[False, 'ms']:.1f} ms, coarse-to-fine {out[True, 'ms']:.1f} ms "
                  f"({out[False, 'ms'] / out[True, 'ms']:.1f}x faster; results differ by {diff:.1e} px/deg)")
            part.place((0.0, 0.0), 0.0)
            cell.reset_clock()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=20)
    ap.add_argument("--thickness", type=float, nargs="+", default=[2.0, 20.0])
    ap.add_argument("--noise", type=float, default=0.0)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    physics = make_config().physics
    speed(physics, args.repeat)
    for thickness in args.thickness:
        accuracy(physics, thickness, args.poses, args.noise, args.seed)


if __name__ == "__main__":
    main()
