"""The oblique mid view (``cell=precision_oblique``: camera 1 10° above the horizontal): eq. 11 then
ties v1 to u1, the two-view features are the end faces' centres, and those obey the epipolar
constraint where the silhouettes' ends do not (they are different object points in the two views)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.vision import test_features as scene
from workbench.vision import features as F
from workbench.vision.epipolar import epipolar_distance, fundamental_from_projections, projection
from workbench.vision.frames import EpipolarState

POSES = [(0.0, 0.0, 1.0, 0.0, 0.0), (-0.8, 0.9, 1.3, 0.6, -0.8), (0.7, -1.1, 1.6, -1.0, 0.5)]


@pytest.fixture(scope="module")
def oblique():
    yield from scene.at_home("cell=precision_oblique")


def test_eq_11_ties_v1_to_u1_in_the_oblique_view(oblique, config):
    """The side view's epipolar lines slope by about tan 10° (level views: flat), so v1 changes
    with u1 at fixed (u2, v2)."""
    slopes = {}
    for name, cell_cfg in (("level", None), ("oblique", oblique)):
        if cell_cfg is None:
            cell_cfg = scene.precision_cell()
        try:
            F_ = fundamental_from_projections(*(projection(cell_cfg.cameras[v]) for v in scene.VIEWS))
            state = EpipolarState(F_)
            a, b = state.complete([[150.0, 160.0, -120.0], [170.0, 160.0, -120.0]])  # frame coordinates: (u, -v)
            slopes[name] = (b[1] - a[1]) / (b[0] - a[0])
        finally:
            if name == "level":
                cell_cfg.close()
    assert abs(slopes["level"]) < 0.01
    assert abs(slopes["oblique"]) == pytest.approx(math.tan(math.radians(10.0)), rel=0.15)


def test_centre_features_obey_the_epipolar_constraint(oblique):
    """Object 1's two-view feature (the sleeve's bottom face centre) lies on its epipolar line within
    a pixel; the silhouettes' ends (the nearest rim point from above, the face's edge level) miss it
    by ~ρ sin 10°: about 12 px."""
    cams = [oblique.cameras[v] for v in scene.VIEWS]
    F_ = fundamental_from_projections(*(projection(c) for c in cams))
    gap0 = scene.home_gap(oblique)
    sleeve = oblique.parts["sleeve"]
    for pose in POSES:
        scene.place(oblique, gap0, *pose)
        images = scene.render(oblique)
        found = scene.measure(oblique, images)
        (f1, _), (f2, _) = found["side", "sleeve"], found["mid", "sleeve"]
        assert f1 is not None and f2 is not None, pose
        assert f2.silhouette is not None  # the mid view fits the rim ellipse
        measured = epipolar_distance(F_, [[f1.u, f1.v]], [[f2.u, f2.v]])[0]
        silhouettes = epipolar_distance(F_, [f1.end_point], [f2.end_point])[0]
        assert abs(measured) < 1.5, (pose, measured)
        assert abs(silhouettes) > 8.0, (pose, silhouettes)
        truth = F.ground_truth(cams[1], sleeve, "bottom", point="centre")
        assert abs(f2.v - truth.v - F.RENDER_OFFSET[1]) < 2.0 and abs(f2.u - truth.u - F.RENDER_OFFSET[0]) < 1.0


def test_the_trackers_expect_the_commanded_moves(oblique):
    """A pose-alignment step moves the objects in the images by what the controllers predict
    (``image_motion``: the calibrated cameras and manipulator 3's kinematics), within a pixel; told
    so (``TwoViews.expect``), the trackers keep both objects through a 2.3° attitude step (-1° to 1.3°) (the jump
    that lost the cavity's top out of its ROI, README) together with a 0.3 mm move of the sleeve."""
    from workbench.control.visual import AttitudeController, PositionController, triangulate
    from workbench.vision.objects import TwoViews

    cams = [oblique.cameras[v] for v in scene.VIEWS]
    Ps = [projection(c) for c in cams]
    gap0 = scene.home_gap(oblique)
    sleeve, cavity, m3 = oblique.parts["sleeve"], oblique.parts["cavity"], oblique.manipulators["m3"]
    start, step, dq = (0.2, -0.3, 1.2, -1.0, 0.0), (0.3, -0.2, 0.2), (2.3, 0.0)
    scene.place(oblique, gap0, *start)
    vision = TwoViews(cams)
    vision.start(sleeve, cavity)
    values = vision.read([scene.render(oblique)[v] for v in scene.VIEWS])
    assert values is not None
    def centres():  # the end faces' centres projected from the parts' poses: the points that move
        out = {}
        for key, part, end in (("Ip1", sleeve, "bottom"), ("Ip2", cavity, "top")):
            truths = [F.ground_truth(cam, part, end, point="centre") for cam in cams]
            out[key] = [c for g in truths for c in (g.u, g.v)]
        return out

    before = centres()
    q = [s.target / s.scale for s in m3.servos]
    X2 = triangulate(*Ps, values["Ip2"][:2], values["Ip2"][2:])
    motion1 = PositionController(*Ps).image_motion(values["Ip1"], step)
    motion2 = AttitudeController(*Ps, m3.cfg).image_motion(q, X2, dq)
    x, y, gap, rx, ry = start
    scene.place(oblique, gap0, x + step[0], y + step[1], gap + step[2], rx + dq[0], ry + dq[1])
    after = centres()
    for key, predicted in (("Ip1", motion1), ("Ip2", motion2)):
        moved = np.subtract(after[key], before[key])
        assert np.abs(moved - predicted).max() < 1.0, (key, moved, predicted)
    assert np.abs(motion2).max() > 10.0  # a move beyond the ROIs' margins
    vision.expect(1, motion1)
    vision.expect(2, motion2)
    values = vision.read([scene.render(oblique)[v] for v in scene.VIEWS])
    assert values is not None
    after = vision.truth(sleeve, cavity)  # what the trackers measure (a level rim: the silhouette's end)
    offset = np.tile(F.RENDER_OFFSET, 2)
    for key in ("Ip1", "Ip2"):  # found where they are, within the features' tolerances (test_features)
        assert np.abs(np.subtract(values[key], np.add(after[key], offset))).max() < 2.5, (key, values[key], after[key])
