"""Reference frames on image features and the epipolar-reduced two-view state (seed 001,
section V.A-B, eqs. 10 and 11), checked on the gantry cell's real overview/close-up cameras."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.cell import Cell
from workbench.vision.epipolar import epipolar_distance, fundamental_from_projections, projection
from workbench.vision.frames import EpipolarState, ReferenceFrame, wrap_deg


@pytest.fixture(scope="module")
def cameras(config):
    cfg = config()  # the gantry cell: an overview and an oblique close-up camera
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        a, b = cell.cameras["overview"], cell.cameras["closeup"]
        yield a, b, fundamental_from_projections(projection(a), projection(b))


def _points(n: int, seed: int = 0) -> np.ndarray:
    """Points in the volume both cameras see (around the hole, mm)."""
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(40, 80, n), rng.uniform(0, 40, n), rng.uniform(5, 35, n)]


def _frame(rng, cam) -> ReferenceFrame:
    return ReferenceFrame(rng.uniform(0, cam.width), rng.uniform(0, cam.height), rng.uniform(-180, 180))


def _same_angle(a, b, tol=1e-9) -> bool:
    return bool(np.all(np.abs(wrap_deg(np.asarray(a) - np.asarray(b))) < tol))


# --- reference frames ------------------------------------------------------------------------

def test_frame_round_trips_points_and_angles():
    rng = np.random.default_rng(0)
    for _ in range(20):
        f = ReferenceFrame(*rng.uniform(-300, 300, 2), rng.uniform(-360, 360))
        pts = rng.uniform(-500, 500, (50, 2))
        assert np.allclose(f.from_frame(f.to_frame(pts)), pts, atol=1e-9)
        assert np.allclose(f.to_frame(f.from_frame(pts)), pts, atol=1e-9)
        assert f.to_frame(pts[0]).shape == (2,) and np.allclose(f.to_frame(pts[0]), f.to_frame(pts)[0])
        h = np.c_[pts, np.ones(50)] @ f.matrix.T  # the matrix maps like to_frame
        assert np.allclose(h[:, :2], f.to_frame(pts)) and np.allclose(h[:, 2], 1)
        assert np.allclose(f.inverse @ f.matrix, np.eye(3))
        assert np.isclose(np.linalg.det(f.matrix[:2, :2]), -1)  # mirrored w.r.t. pixels (v down)
        angles = rng.uniform(-720, 720, 30)
        assert _same_angle(f.angle_from_frame(f.angle_in_frame(angles)), angles)
        assert np.all(np.abs(f.angle_in_frame(angles)) <= 180)
        # angles transform like direction vectors: image direction (cos t, -sin t) in pixels
        t = np.radians(angles)
        d = f.to_frame(np.c_[np.cos(t), -np.sin(t)] + [f.u, f.v])
        assert _same_angle(np.degrees(np.arctan2(d[:, 1], d[:, 0])), f.angle_in_frame(angles), 1e-7)


def test_theta_90_frame_is_x_right_y_up():
    f = ReferenceFrame(100.0, 50.0, 90.0)
    assert np.allclose(f.to_frame([100, 50]), [0, 0])
    assert np.allclose(f.to_frame([101, 50]), [1, 0])  # +u -> +x
    assert np.allclose(f.to_frame([100, 49]), [0, 1])  # image up (-v) -> +y
    assert np.allclose(f.x_axis, [1, 0]) and np.allclose(f.y_axis, [0, -1])
    g = ReferenceFrame(0.0, 0.0, 0.0)  # axis pointing right: y = +u, x = y turned clockwise = down
    assert np.allclose(g.to_frame([1, 0]), [0, 1]) and np.allclose(g.to_frame([0, 1]), [1, 0])
    h = ReferenceFrame(0.0, 0.0, 45.0)  # up-right as displayed
    assert np.allclose(h.to_frame([1, -1]), [0, np.sqrt(2)])


def test_parallel_direction_is_90_degrees():
    for theta in (-170.0, -30.0, 0.0, 37.5, 90.0, 179.0):
        f = ReferenceFrame(10.0, 20.0, theta)
        assert np.isclose(f.angle_in_frame(theta), 90.0)
        assert np.isclose(f.angle_in_frame(theta + 360.0), 90.0)
        assert np.isclose(f.angle_in_frame(theta + 180.0), -90.0)  # antiparallel
        assert np.isclose(f.angle_in_frame(theta - 90.0), 0.0)  # along the frame's x-axis
        assert np.isclose(f.angle_from_frame(90.0), wrap_deg(theta))


def test_identity_frame_is_the_image_frame_with_v_flipped():
    f = ReferenceFrame.identity()
    assert np.allclose(f.matrix, np.diag([1.0, -1.0, 1.0]))
    assert np.allclose(f.to_frame([[3.0, 4.0], [-1.0, 2.5]]), [[3.0, -4.0], [-1.0, -2.5]])
    assert np.isclose(f.angle_in_frame(30.0), 30.0) and np.isclose(f.angle_in_frame(-120.0), -120.0)
    assert ReferenceFrame.from_feature([0, 0, 90]) == f


def test_frame_input_is_checked():
    with pytest.raises(ValueError, match="finite"):
        ReferenceFrame(np.nan, 0, 0)
    with pytest.raises(ValueError, match="theta_deg"):
        ReferenceFrame.from_feature([1, 2])
    with pytest.raises(ValueError, match=r"expected \(2,\) or \(n, 2\)"):
        ReferenceFrame.identity().to_frame(np.zeros((4, 3)))


# --- epipolar state --------------------------------------------------------------------------

def test_complete_recovers_v1_with_real_cameras_and_random_frames(cameras):
    a, b, F = cameras
    rng = np.random.default_rng(1)
    pts = _points(200)
    x1, x2 = a.project(pts), b.project(pts)
    for _ in range(10):
        state = EpipolarState(F, _frame(rng, a), _frame(rng, b))
        full = state.from_pixels(x1, x2)
        assert np.abs(state.residual(full)).max() < 1e-12 * np.linalg.norm(state.F_prime) * np.abs(full).max() ** 2
        reduced = state.reduce(full)
        assert reduced.shape == (200, 3) and np.array_equal(reduced, full[:, [0, 2, 3]])
        back = state.complete(reduced)
        assert np.abs(back[:, 1] - full[:, 1]).max() < 1e-6  # v1 recovered (px)
        assert np.array_equal(back[:, [0, 2, 3]], reduced)
        p1, p2 = state.to_pixels(back)
        assert np.abs(p1 - x1).max() < 1e-6 and np.abs(p2 - x2).max() < 1e-9
        single = state.complete(reduced[0])
        assert single.shape == (4,) and np.allclose(single, back[0])


def test_completed_states_satisfy_the_epipolar_constraint_in_pixels(cameras):
    """Any reduced state, not only one taken from a real point, completes onto the epipolar line."""
    a, b, F = cameras
    rng = np.random.default_rng(2)
    state = EpipolarState(F, _frame(rng, a), _frame(rng, b))
    x2 = b.project(_points(100, seed=3))
    reduced = np.c_[rng.uniform(-200, 200, 100), state.frame2.to_frame(x2)]  # arbitrary u1
    p1, p2 = state.to_pixels(state.complete(reduced))
    assert epipolar_distance(F, p1, p2).max() < 1e-6
    h1, h2 = np.c_[p1, np.ones(100)], np.c_[p2, np.ones(100)]
    assert np.abs(np.sum(h2 * (h1 @ F.T), axis=1)).max() < 1e-9  # x2ᵀ F x1 = 0 (OpenCV)


def test_identity_frames_work(cameras):
    a, b, F = cameras
    state = EpipolarState(F)  # both frames default to the identity: image frames
    D = np.diag([1.0, -1.0, 1.0])
    assert np.allclose(state.F_prime, D @ F.T @ D)
    pts = _points(50, seed=4)
    x1, x2 = a.project(pts), b.project(pts)
    full = state.from_pixels(x1, x2)
    assert np.allclose(full, np.c_[x1[:, 0], -x1[:, 1], x2[:, 0], -x2[:, 1]])
    back = state.complete(state.reduce(full))
    assert np.abs(back[:, 1] - full[:, 1]).max() < 1e-6


def test_undefined_v1_raises(cameras):
    a, b, F = cameras
    x2 = b.project(_points(1, seed=5))[0]
    l1 = F.T @ np.r_[x2, 1.0]  # its epipolar line in image 1: l1[0] u + l1[1] v + l1[2] = 0
    along = np.degrees(np.arctan2(l1[0], l1[1]))  # the line's direction angle as displayed
    state = EpipolarState(F, ReferenceFrame(160.0, 120.0, along), ReferenceFrame(100.0, 80.0, 10.0))
    reduced = np.r_[0.0, state.frame2.to_frame(x2)]
    with pytest.raises(ValueError, match="parallel to the v-axis"):
        state.complete(reduced)
    with pytest.raises(ValueError, match=r"rows \[1\]"):
        state.complete(np.vstack([np.r_[0.0, 5.0, 5.0], reduced]))
    tilted = EpipolarState(F, ReferenceFrame(160.0, 120.0, along + 1.0), state.frame2)
    assert np.isfinite(tilted.complete(reduced)).all()  # a degree off the line: defined again
    e2 = np.linalg.svd(F.T)[2][-1]  # the epipole in image 2 has no epipolar line at all
    with pytest.raises(ValueError, match="epipole"):
        state.complete(np.r_[0.0, state.frame2.to_frame(e2[:2] / e2[2])])


def test_state_input_is_checked(cameras):
    _, _, F = cameras
    with pytest.raises(ValueError, match="3 x 3"):
        EpipolarState(np.eye(4))
    with pytest.raises(ValueError, match="ReferenceFrame"):
        EpipolarState(F, (0, 0, 90))
    state = EpipolarState(F)
    with pytest.raises(ValueError, match=r"expected \(4,\) or \(n, 4\)"):
        state.reduce(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"expected \(3,\) or \(n, 3\)"):
        state.complete(np.zeros(4))
