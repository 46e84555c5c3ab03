"""Fundamental matrix of two of the cell's cameras: from their projection matrices, and
re-estimated from correspondences with OpenCV; both must agree (seed 001, section IV); also for the
precision cell's microscopes, with eq. 11 recovering v1."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.cell import Cell
from workbench.vision.epipolar import (epipolar_distance, fundamental_from_matches,
                                       fundamental_from_projections, normalized, projection)
from workbench.vision.frames import EpipolarState, ReferenceFrame


@pytest.fixture(scope="module")
def cameras(config):
    cfg = config()  # the gantry cell: an overview and an oblique close-up camera
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        yield cell.cameras["overview"], cell.cameras["closeup"]


def _points(n: int, seed: int = 0) -> np.ndarray:
    """Points in the volume both cameras see (around the hole, mm)."""
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(40, 80, n), rng.uniform(0, 40, n), rng.uniform(5, 35, n)]


def test_projection_matrix_maps_like_the_camera(cameras):
    for cam in cameras:
        pts = _points(20)
        h = np.c_[pts, np.ones(len(pts))] @ projection(cam).T
        assert np.allclose(h[:, :2] / h[:, 2:], cam.project(pts), atol=1e-9)


def test_fundamental_matrices_from_projections_and_from_matches_agree(cameras):
    a, b = cameras
    F = fundamental_from_projections(projection(a), projection(b))
    pts = _points(60)
    x1, x2 = a.project(pts), b.project(pts)
    assert epipolar_distance(F, x1, x2).max() < 1e-8  # exact geometry: matches lie on their lines
    F_cv = fundamental_from_matches(x1, x2)
    assert np.abs(F_cv - F).max() < 1e-6, (F, F_cv)
    held_out = _points(30, seed=1)  # and the re-estimate holds on points it was not fitted to
    assert epipolar_distance(F_cv, a.project(held_out), b.project(held_out)).max() < 1e-4


def test_noisy_matches_give_a_nearby_matrix(cameras):
    a, b = cameras
    F = fundamental_from_projections(projection(a), projection(b))
    pts, rng = _points(200), np.random.default_rng(2)
    x1 = a.project(pts) + rng.normal(0, 0.3, (200, 2))  # 0.3 px of feature noise
    x2 = b.project(pts) + rng.normal(0, 0.3, (200, 2))
    F_cv = fundamental_from_matches(x1, x2)
    test = _points(50, seed=3)
    assert np.median(epipolar_distance(F_cv, a.project(test), b.project(test))) < 0.5
    assert np.median(epipolar_distance(F, a.project(test), b.project(test))) < 1e-8


def test_bad_input_is_refused(cameras):
    a, _ = cameras
    with pytest.raises(ValueError, match="share their centre"):
        fundamental_from_projections(projection(a), projection(a))
    with pytest.raises(ValueError, match="expected 3 x 4"):
        fundamental_from_projections(np.eye(3), projection(a))
    with pytest.raises(ValueError, match=">= 8"):
        fundamental_from_matches(np.zeros((5, 2)), np.zeros((5, 2)))
    assert np.allclose(normalized(-2 * np.eye(3)), np.eye(3) / np.sqrt(3))


@pytest.fixture(scope="module")
def microscopes(config):
    """The precision cell's side (image 1) and mid (image 2) microscopes."""
    cfg = config("experiment=precision_align")
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        cell.settle(0.5)
        yield cell.cameras["side"], cell.cameras["mid"]


def test_fundamental_matrix_of_the_microscopes(microscopes):
    """F between the side (image 1) and mid (image 2) views, from the calibration and re-estimated
    by cv2.findFundamentalMat from correspondences, agree; and eq. 11 recovers v1."""
    side, mid = microscopes
    F = fundamental_from_projections(projection(side), projection(mid))
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-2, 2, (80, 2)), rng.uniform(23.5, 28.5, 80)]  # the microscopes' shared view
    x1, x2 = side.project(pts), mid.project(pts)
    assert epipolar_distance(F, x1, x2).max() < 1e-6
    F_cv = fundamental_from_matches(x1[:60], x2[:60])
    assert epipolar_distance(F_cv, x1[60:], x2[60:]).max() < 1e-3  # held-out points on their lines
    frames = [ReferenceFrame(150.0, 170.0, 91.0), ReferenceFrame(165.0, 160.0, 89.5)]
    state = EpipolarState(F, *frames)
    full = np.c_[frames[0].to_frame(x1), frames[1].to_frame(x2)]
    assert np.abs(state.complete(state.reduce(full))[:, 1] - full[:, 1]).max() < 1e-6
