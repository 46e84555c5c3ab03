"""Contour-primitive features (``workbench.vision.features``) on real renders of the precision cell:
the sleeve's bottom end and the cavity's top end in the side and mid views, and the glue needle's
tip over the inserted sleeve, against the truth projected from the parts' poses (plus the
renderer's constant offset ``RENDER_OFFSET``).

The scene helpers here are also ``bench/vision_features.py``'s."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from tests.conftest import make_config
from workbench.cell import Cell
from workbench.vision import features as F
from workbench.vision import objects

VIEWS = ("side", "mid")
OBJECTS = (("sleeve", "bottom"), ("cavity", "top"))  # part, end
BACKLIGHTS = ("back_side", "back_mid")
# random poses: sleeve offsets (m1 x, y) x in -1.5..+1.1 mm (gripper 1's palm, 1.8 mm from the
# sleeve's axis, stays 0.2 mm clear of the glue needle at x = +3.3 mm), y within +-1.5 mm; gap
# between the sleeve's bottom and the cavity's top 0.6-2.0 mm (the teacher aligns to 0.6 mm);
# cavity tilts (m3 rx, ry) within +-1.5°
X, Y, GAP, TILT = (-1.5, 1.1), (-1.5, 1.5), (0.6, 2.0), 1.5
# |extracted - truth| limits, px, px, deg: the largest errors measured over 2 x 100 random poses
# (bench/vision_features.py, seeds 0 and 1; see the README) plus about 30%. Dominant terms: edge
# quantization (the renderer does not antialias), the cavity's lit chamfer and its tilt in the side
# view, and in the mid view the cavity's lit end face: tilted by more than about 1° towards the
# camera it shows, is brighter than the mid level and counts as background (v up to 2.2 px low).
TOLERANCE = {("side", "sleeve"): (0.8, 1.5, 0.2), ("side", "cavity"): (1.4, 2.2, 1.7),
             ("mid", "sleeve"): (0.8, 1.5, 0.4), ("mid", "cavity"): (1.1, 2.8, 1.2)}
# the needle's tip (2 x 60 positions): in the mid view it is out of focus behind the sleeve and its
# edges' stretch is short (1.3 widths, 20 px), so a one-pixel step of an edge tilts θ by up to 2°
NEEDLE_TOLERANCE = {"side": (0.7, 1.2, 0.2), "mid": (0.9, 1.0, 2.7)}
# px, px, deg: a feature's largest change with the backlights scaled, per object (2 x 30 poses:
# at 0.4 at most 0.31 px, the sleeve's v; at 1.6 the background saturates at 255 and the cavity's
# lit chamfer and end face get brighter than the mid level, so its top is found up to 5.6 px lower)
LIGHT_TOLERANCE = {(0.4, "sleeve"): (0.2, 0.4, 0.2), (0.4, "cavity"): (0.2, 0.4, 0.2),
                   (1.6, "sleeve"): (0.4, 0.4, 0.4), (1.6, "cavity"): (0.4, 7.0, 0.4)}


def precision_cell(*overrides: str) -> Cell:
    cfg = make_config("cell=precision", *overrides)
    cell = Cell(cfg.physics, cfg.cell, seed=0)
    cell.settle(0.5)
    return cell


def at_home(*overrides: str):
    """A module fixture's body: the precision cell (with ``overrides``), its home gap measured,
    closed after."""
    cell = precision_cell(*overrides)
    home_gap(cell)
    yield cell
    cell.close()


def home_gap(cell: Cell) -> float:
    """Gap (mm) between the sleeve's bottom and the cavity's top with m1 and m3 at home: measured
    on the first call (on a fresh cell), then remembered on the cell."""
    if not hasattr(cell, "_features_home_gap"):
        sleeve = cell.parts["sleeve"]
        cell._features_home_gap = sleeve.pose()[0][2] - sleeve.spec.extra["bottom_offset"] - cell.parts["cavity"].top
    return cell._features_home_gap


def place(cell: Cell, gap0: float, x: float, y: float, gap: float, rx: float, ry: float) -> None:
    """Move the sleeve (m1, relative to home) and tilt the cavity (m3), and wait until at rest."""
    cell.manipulators["m3"].move(rx=rx, ry=ry)
    cell.manipulators["m1"].move(x=x, y=y, z=gap - gap0)
    for _ in range(40):
        cell.settle(0.25)
        if cell.manipulators["m1"].settled(0.002) and cell.manipulators["m3"].settled(0.002):
            return
    raise AssertionError(f"the manipulators did not settle at x={x}, y={y}, gap={gap}, rx={rx}, ry={ry}")


def random_pose(rng: np.random.Generator) -> tuple[float, float, float, float, float]:
    x, y = rng.uniform(*X), rng.uniform(*Y)
    rx, ry = rng.uniform(-TILT, TILT, 2)
    return float(x), float(y), float(rng.uniform(*GAP)), float(rx), float(ry)


def measure(cell: Cell, images: dict, rng: np.random.Generator | None = None, guess_px: float = 4.0):
    """{(view, part): (extracted Feature or None, truth Feature with RENDER_OFFSET added)}, as the
    two-view tracking finds them (``workbench.vision.objects``: the end faces' centres, each ROI's
    margin half way to the other object's end), each tracker started at the truth's silhouette end
    displaced by up to ``guess_px`` (a nominal-pose guess)."""
    out = {}
    for view in VIEWS:
        cam = cell.cameras[view]
        trackers, truths = [], []
        for part, end in OBJECTS:
            gt = objects.truth(cam, cell.parts[part], end)
            tracker = objects.tracker(cam, cell.parts[part], end)
            d = rng.uniform(-guess_px, guess_px, 2) if rng is not None else (0.0, 0.0)
            tracker.reset((gt.end_point[0] + d[0], gt.end_point[1] + d[1]))
            trackers.append(tracker)
            truths.append(F.Feature(gt.u + F.RENDER_OFFSET[0], gt.v + F.RENDER_OFFSET[1], gt.theta, width=gt.width))
        half = (trackers[1].centre[1] - trackers[0].centre[1]) / 2
        for (part, _), tracker, gt in zip(OBJECTS, trackers, truths):
            tracker.margin = int(np.clip(half, 3, tracker.size[1] // 3))
            out[view, part] = (tracker.update(images[view]), gt)
    return out


# the glue sub-skill's scene: the needle's tip (x, y from the sleeve's axis, height above its top)
# near the sleeve's top rim (the teacher aligns it at x = +1.5 mm, 0.15 mm above)
NEEDLE_X, NEEDLE_Y, NEEDLE_H = (1.3, 1.7), (-0.3, 0.3), (0.15, 1.0)


def wait(cell: Cell, *manipulators: str, what: str = "") -> None:
    for _ in range(60):
        cell.settle(0.1)
        if all(cell.manipulators[m].settled(0.002) for m in manipulators):
            return
    raise AssertionError(f"{', '.join(manipulators)} did not settle {what}")


def glue_cell(*overrides: str) -> Cell:
    """The precision cell as the glue sub-skill finds it: the sleeve inserted on the cavity down to
    0.05 mm above manipulator 3's plate, released, gripper 1 lifted 12 mm. Manipulators 1 and 2
    move 10x faster than configured (only to save simulated time; the insertion itself runs at the
    configured 2 mm/s)."""
    fast = [f"cell.manipulators.{m}.axes.{a}.{key}={value}" for m in ("m1", "m2") for a in "xyz"
            for key, value in (("max_velocity", 20), ("max_acceleration", 400))]
    cfg = make_config("cell=precision", *fast, *overrides)
    cell = Cell(cfg.physics, cfg.cell, seed=0)
    cell.settle(0.5)
    sleeve, cavity, m1 = cell.parts["sleeve"], cell.parts["cavity"], cell.manipulators["m1"]
    (sx, sy, sz), (cx, cy, cz) = sleeve.pose()[0], cavity.pose()[0]
    sz -= sleeve.spec.extra["bottom_offset"]  # the sleeve's bottom
    floor = cz - cavity.spec.extra["bottom_offset"] + 0.05
    m1.move(x=cx - sx, y=cy - sy, z=cavity.top + 0.3 - sz)
    wait(cell, "m1", what="above the cavity")
    m1.move(speed_scale=0.1, z=floor - sz)
    wait(cell, "m1", what="inserting")
    m1.gripper.open()
    cell.settle(0.3)
    m1.move(z=floor - sz + 12.0)
    wait(cell, "m1", what="moving out")
    (sx, sy, sz) = sleeve.pose()[0]  # over the cavity, down on the plate
    assert math.hypot(sx - cx, sy - cy) < 0.01 and sz - sleeve.spec.extra["bottom_offset"] < floor, (sx, sy, sz)
    cell._glue_needle_home = np.asarray(cell.parts["needle"].pose()[0])
    return cell


def place_needle(cell: Cell, x: float, y: float, h: float) -> None:
    """The needle's tip to (x, y) mm from the sleeve's axis, h mm above the sleeve's top (m2)."""
    needle, sleeve = cell.parts["needle"], cell.parts["sleeve"]
    home = cell._glue_needle_home
    tip = home[2] - needle.spec.extra["bottom_offset"]
    (sx, sy, _), top = sleeve.pose()[0], sleeve.pose()[0][2] - sleeve.spec.extra["bottom_offset"] + sleeve.spec.extra["height"]
    cell.manipulators["m2"].move(x=sx + x - home[0], y=sy + y - home[1], z=top + h - tip)
    wait(cell, "m2", what=f"at x={x}, y={y}, h={h}")


def random_needle(rng: np.random.Generator) -> tuple[float, float, float]:
    return float(rng.uniform(*NEEDLE_X)), float(rng.uniform(*NEEDLE_Y)), float(rng.uniform(*NEEDLE_H))


def measure_needle(cell: Cell, images: dict, rng: np.random.Generator | None = None, guess_px: float = 2.0):
    """{view: (the needle's tip Feature or None, truth + RENDER_OFFSET)}, as the two-view tracking
    finds it (``workbench.vision.objects``: a thin object's options, the ROI's margin half way to
    the sleeve's top), the tracker started up to ``guess_px`` off the truth."""
    out = {}
    for view in VIEWS:
        cam = cell.cameras[view]
        gt = objects.truth(cam, cell.parts["needle"], "bottom")
        top = objects.truth(cam, cell.parts["sleeve"], "top").end_point
        gt = F.Feature(gt.u + F.RENDER_OFFSET[0], gt.v + F.RENDER_OFFSET[1], gt.theta, width=gt.width)
        tracker = objects.tracker(cam, cell.parts["needle"], "bottom")
        d = rng.uniform(-guess_px, guess_px, 2) if rng is not None else (0.0, 0.0)
        tracker.reset((gt.u + d[0], gt.v + d[1]))
        tracker.margin = int(np.clip((top[1] - gt.v) / 2, 3, tracker.size[1] // 3))
        out[view] = (tracker.update(images[view]), gt)
    return out


def render(cell: Cell) -> dict:
    return {view: cell.cameras[view].render(cell.lights) for view in VIEWS}


def error(feature: F.Feature, truth: F.Feature) -> np.ndarray:
    e = feature.as_array() - truth.as_array()
    e[2] = (e[2] + 90.0) % 180.0 - 90.0
    return e


@pytest.fixture(scope="module")
def cell():
    yield from at_home()


@pytest.fixture(scope="module")
def poses(cell):
    """10 random poses: [(pose, images, measurements)]."""
    rng = np.random.default_rng(7)
    gap0 = home_gap(cell)
    out = []
    for _ in range(10):
        pose = random_pose(rng)
        place(cell, gap0, *pose)
        images = render(cell)
        out.append((pose, images, measure(cell, images, rng)))
    return out


# -- on renders of the precision cell -------------------------------------------------------------

def test_features_match_the_truth_at_random_poses(poses):
    errors = {key: [] for key in TOLERANCE}
    for pose, _, found in poses:
        for key, (feature, truth) in found.items():
            assert feature is not None, f"{key} not found at pose {np.round(pose, 3)}"
            e = error(feature, truth)
            assert np.all(np.abs(e) <= TOLERANCE[key]), (
                f"{key} at pose {np.round(pose, 3)}: error {e.round(3)} (u, v px, θ deg), limit {TOLERANCE[key]}")
            assert feature.contrast > 50 and sum(feature.edges_used) > 60
            errors[key].append(e)
    for key, e in errors.items():  # the rms is well inside the limits too
        rms = np.sqrt(np.mean(np.square(e), axis=0))
        assert np.all(rms <= 0.6 * np.asarray(TOLERANCE[key])), (key, rms)


def test_aligned_objects_have_the_same_angle(cell):
    """The paper's 90.002°: untilted, both objects' axes are (about) vertical in both views. (The
    cavity may keep a tilt of ~0.2° in its holder after the random poses' tilts.)"""
    place(cell, home_gap(cell), 0.0, 0.0, 1.5, 0.0, 0.0)
    for (view, part), (feature, truth) in measure(cell, render(cell)).items():
        assert truth.theta == pytest.approx(90.0, abs=0.05 if part == "sleeve" else 0.4), (view, part)
        limit = 0.3 if part == "sleeve" else TOLERANCE[view, part][2]
        assert feature.theta == pytest.approx(truth.theta, abs=limit), (view, part)


@pytest.mark.parametrize("scale", [0.4, 1.6])
def test_robust_to_the_light_level(cell, poses, scale):
    pose, images, found = poses[0]
    place(cell, home_gap(cell), *pose)
    try:
        for name in BACKLIGHTS:
            cell.lights[name].set(scale)
        dimmed = render(cell)
    finally:
        for name in BACKLIGHTS:
            cell.lights[name].set(1.0)
    assert abs(dimmed["side"].mean() - images["side"].mean()) > 20  # the light level did change
    again = measure(cell, dimmed)
    for key, (feature, _) in found.items():
        other = again[key][0]
        assert other is not None, key
        e = error(other, feature)
        assert np.all(np.abs(e) <= LIGHT_TOLERANCE[scale, key[1]]), (key, scale, e.round(3))


def test_lights_off_gives_none(cell, poses):
    pose, _, found = poses[0]
    place(cell, home_gap(cell), *pose)
    try:
        for name in BACKLIGHTS:
            cell.lights[name].set(0.0)
        dark = render(cell)
    finally:
        for name in BACKLIGHTS:
            cell.lights[name].set(1.0)
    for view in VIEWS:
        assert dark[view].max() == 0
    for key, (feature, truth) in measure(cell, dark).items():
        assert feature is None, key


def test_tracker_follows_a_sequence(cell):
    """Started from the nominal pose's projection, the tracker keeps the sleeve's feature while the
    sleeve steps sideways 0.15 mm (6 px) per image."""
    gap0 = home_gap(cell)
    place(cell, gap0, -0.6, 0.0, 1.5, 0.0, 0.0)
    cam, sleeve = cell.cameras["side"], cell.parts["sleeve"]
    start = F.ground_truth(cam, sleeve, "bottom")
    tracker = F.Tracker("bottom", (190, 100), start=(start.u, start.v))
    for k in range(1, 9):
        place(cell, gap0, -0.6 + 0.15 * k, 0.0, 1.5, 0.0, 0.0)
        feature = tracker.update(cam.render(cell.lights))
        truth = F.ground_truth(cam, sleeve, "bottom")
        assert feature is not None, k
        assert abs(feature.u - truth.u - F.RENDER_OFFSET[0]) < 1.0
        assert abs(feature.v - truth.v - F.RENDER_OFFSET[1]) < 1.5
    assert tracker.centre == (feature.u, feature.v)


@pytest.fixture(scope="module")
def glue():
    c = glue_cell()
    yield c
    c.close()


def test_needle_tip_over_the_sleeve_rim(glue):
    """The glue needle's tip (a thin object: the two-view tracking's options) over the inserted
    sleeve's top rim: where the teacher aligns it (x = +1.5 mm, 0.15 mm above) and at random
    positions around it, in both views."""
    rng = np.random.default_rng(11)
    for pos in [(1.5, 0.0, 0.15)] + [random_needle(rng) for _ in range(5)]:
        place_needle(glue, *pos)
        for view, (feature, truth) in measure_needle(glue, render(glue), rng).items():
            assert feature is not None, f"needle not found in the {view} view at {np.round(pos, 3)}"
            e = error(feature, truth)
            assert np.all(np.abs(e) <= NEEDLE_TOLERANCE[view]), (
                f"needle in the {view} view at {np.round(pos, 3)}: error {e.round(3)}, limit {NEEDLE_TOLERANCE[view]}")
            assert feature.contrast > 50 and feature.width == pytest.approx(truth.width, abs=3.0)


# -- on synthetic images -----------------------------------------------------------------------

def synthetic(theta_deg: float, end: str, width: float = 100.0, level=(60.0, 220.0), blur: float = 2.0,
              size=(320, 240), tip=(160.3, 120.7), ss: int = 8, rim: float = 0.0):
    """A dark bar (an object's silhouette) on a bright field, supersampled: axis at θ, its end's
    midpoint at ``tip``, the object lying away from the end; ``rim`` > 0: the end is half an ellipse
    (semi-axes width / 2 across, ``rim`` px along the axis) centred on ``tip``, as a cylinder's end
    rim seen from above."""
    w, h = size
    yy, xx = np.mgrid[:h * ss, :w * ss]
    px, py = (xx + 0.5) / ss, (yy + 0.5) / ss
    t = math.radians(theta_deg)
    up = np.array([math.cos(t), -math.sin(t)])  # along the axis, image up for 0 < θ < 180
    inward = up if end == "bottom" else -up
    along = (px - tip[0]) * inward[0] + (py - tip[1]) * inward[1]
    across = (px - tip[0]) * inward[1] - (py - tip[1]) * inward[0]
    inside = (along >= -rim * np.sqrt(np.clip(1.0 - (2.0 * across / width) ** 2, 0.0, None))) & (np.abs(across) <= width / 2)
    img = np.where(inside, level[0], level[1]).astype(np.float32)
    img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
    if blur > 0:
        img = cv2.GaussianBlur(img, (0, 0), blur)
    return np.clip(img, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("end", F.ENDS)
@pytest.mark.parametrize("theta", [84.0, 90.0, 93.5])
def test_synthetic_bar(end, theta):
    img = synthetic(theta, end)
    tip = (160.3, 120.7)
    roi = (tip[0] - 80, tip[1] - 90, tip[0] + 80, tip[1] + 12) if end == "bottom" else \
        (tip[0] - 80, tip[1] - 12, tip[0] + 80, tip[1] + 90)
    f = F.extract(img, roi, end)
    assert f is not None
    assert f.u == pytest.approx(tip[0], abs=0.1) and f.v == pytest.approx(tip[1], abs=0.1)
    assert f.theta == pytest.approx(theta, abs=0.05)
    assert f.width == pytest.approx(100.0, abs=0.3)
    assert f.contrast == pytest.approx(160.0, abs=10)
    # the same at another light level and from an RGB image
    g = F.extract(np.dstack([(img * 0.4).astype(np.uint8)] * 3), roi, end)
    assert np.allclose(g.as_array(), f.as_array(), atol=0.1)


@pytest.mark.parametrize("end", F.ENDS)
@pytest.mark.parametrize("theta", [86.0, 90.0])
def test_the_rim_centre_of_an_elliptic_end(end, theta):
    """An end seen from 10° above (a rim ellipse 0.17 as deep as it is wide): ``point="centre"``
    finds the ellipse's centre, the silhouette's end is the feature's ``silhouette``, and the default
    point is that silhouette's end."""
    tip, rim = (160.3, 120.7), 0.17 * 50.0
    img = synthetic(theta, end, tip=tip, rim=rim)
    roi = (tip[0] - 80, tip[1] - 90, tip[0] + 80, tip[1] + 22) if end == "bottom" else \
        (tip[0] - 80, tip[1] - 22, tip[0] + 80, tip[1] + 90)
    f = F.extract(img, roi, end, point="centre", end_span=0.8)
    out = np.array([math.cos(math.radians(theta)), -math.sin(math.radians(theta))]) * (1 if end == "top" else -1)
    vertex = np.asarray(tip) + rim * out
    assert f.u == pytest.approx(tip[0], abs=0.2) and f.v == pytest.approx(tip[1], abs=0.2)
    assert np.allclose(f.end_point, vertex, atol=0.3)
    silhouette = F.extract(img, roi, end)
    assert silhouette.silhouette is None and np.allclose(silhouette.end_point, vertex, atol=0.3)
    with pytest.raises(ValueError, match="point"):
        F.extract(img, roi, end, point="middle")


def test_none_without_an_object_or_contrast():
    flat = np.full((240, 320), 200, np.uint8)
    assert F.extract(flat, (40, 40, 280, 200), "bottom") is None
    assert F.extract(np.zeros((240, 320, 3), np.uint8), (40, 40, 280, 200), "top") is None
    faint = synthetic(90.0, "bottom", level=(200.0, 212.0))
    assert F.extract(faint, (80, 30, 240, 133), "bottom") is None
    assert F.extract(synthetic(90.0, "bottom"), (400, 300, 500, 400), "bottom") is None  # outside
    with pytest.raises(ValueError):
        F.extract(flat, (0, 0, 100, 100), "side")


def test_fold_theta_and_tracker_roi():
    assert F.fold_theta((0, -1)) == pytest.approx(90.0) and F.fold_theta((0, 1)) == pytest.approx(90.0)
    assert F.fold_theta((1, -1)) == pytest.approx(45.0) and F.fold_theta((-1, -1)) == pytest.approx(135.0)
    assert F.fold_theta((-1, 0)) == pytest.approx(180.0) and F.fold_theta((1, 0)) == pytest.approx(180.0)
    t = F.Tracker("bottom", (100, 60), start=(50.0, 80.0), margin=10)
    assert t.roi == (0, 30, 100, 90)
    t = F.Tracker("top", (100, 60), start=(50.0, 80.0), margin=10)
    assert t.roi == (0, 70, 100, 130)
    assert np.array_equal(F.Feature(1.0, 2.0, 90.0).as_array(), [1.0, 2.0, 90.0])
    with pytest.raises(ValueError):
        F.Tracker("bottom").roi
