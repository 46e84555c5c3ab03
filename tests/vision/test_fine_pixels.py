"""The microscopes at seed 001's object-space pixel size (``cell=precision_fine``: 3.45 µm sensor
pixels behind the 0.7x zoom, 4.93 µm at the object): the two state views' pixels are in the paper's
0.77-4.93 µm, and the two-view features there find the sleeve's and the cavity's ends within a few
microns, as the same tracking does at the 24 µm pixels in px."""

from __future__ import annotations

import numpy as np
import pytest

from tests.vision import test_features as scene
from tests.vision.test_oblique import POSES
from workbench.experiments.precision.table1 import pixel_um
from workbench.vision.epipolar import projection

pytestmark = pytest.mark.slow  # 1600 x 1200 renders: ~1-2 s an image

PAPER_UM = (3.45 / 4.5, 3.45 / 0.7)  # µm per pixel at the object, the zoom's 4.5x .. 0.7x
# |extracted - truth| limits, px, px, deg at ~4.8 µm per pixel: the largest errors measured over these
# 7 poses plus about 30% (θ at least 0.02°). The mid view's sleeve has the largest (beside a tilted
# cavity's lit end face: in one pose 3.4 px and 0.9°); the others are within 1.3 px (6 µm) and 0.04°.
TOLERANCE = {("side", "sleeve"): (0.45, 1.25, 0.02), ("side", "cavity"): (0.2, 1.15, 0.05),
             ("mid", "sleeve"): (4.5, 3.9, 1.15), ("mid", "cavity"): (0.3, 1.65, 0.02)}


@pytest.fixture(scope="module")
def fine():
    yield from scene.at_home("cell=precision_fine")


def test_the_state_views_pixels_are_the_papers(fine):
    """As Table I converts its pixels to µm: at the cavity's end, depth over focal length."""
    end = np.asarray(fine.parts["cavity"].pose()[0], float)
    side, mid = (pixel_um(projection(fine.cameras[v]), end) for v in scene.VIEWS)
    for size in (side, mid):
        assert PAPER_UM[0] <= size <= PAPER_UM[1], (side, mid)
    assert side == pytest.approx(4.77, abs=0.03) and mid == pytest.approx(4.86, abs=0.03)


def test_the_two_view_features_at_the_papers_pixels(fine):
    """Real renders at 1600 x 1200 px (no supersampling), the trackers of ``workbench.vision.objects``
    started at the truth: every end within its tolerance; the side view's sleeve within 1.25 px
    (6 µm), where the 24 µm pixels' test allows 1.5 px (36 µm)."""
    gap0 = scene.home_gap(fine)
    rng = np.random.default_rng(0)
    for pose in [*POSES, *(scene.random_pose(rng) for _ in range(4))]:
        scene.place(fine, gap0, *pose)
        found = scene.measure(fine, scene.render(fine))
        for key, (feature, truth) in found.items():
            assert feature is not None, (pose, key)
            error = np.abs(scene.error(feature, truth))
            assert np.all(error <= TOLERANCE[key]), (pose, key, error)
