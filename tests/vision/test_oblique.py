"""The oblique mid view (``cell=precision_oblique``: camera 1 10° above the horizontal): eq. 11 then
ties v1 to u1, the two-view features are the end faces' centres, and those obey the epipolar
constraint where the silhouettes' ends do not (they are different object points in the two views)."""

from __future__ import annotations

import math

import pytest

from tests.vision import test_features as scene
from workbench.vision import features as F
from workbench.vision.epipolar import epipolar_distance, fundamental_from_projections, projection
from workbench.vision.frames import EpipolarState

POSES = [(0.0, 0.0, 1.0, 0.0, 0.0), (-0.8, 0.9, 1.3, 0.6, -0.8), (0.7, -1.1, 1.6, -1.0, 0.5)]


@pytest.fixture(scope="module")
def oblique():
    cell = scene.precision_cell("cell=precision_oblique")
    scene.home_gap(cell)
    yield cell
    cell.close()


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
