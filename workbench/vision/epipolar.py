"""Two-view geometry of the cell's calibrated cameras (seed 001, section IV): projection
matrices from the simulator's calibration, the fundamental matrix from them, and the same matrix
re-estimated from point correspondences with OpenCV, to check one against the other.

Pixels follow ``workbench.cell.camera.Camera``: continuous (u, v), u right, v down; a point x1 in
image 1 and its match x2 in image 2 satisfy x2ᵀ F x1 = 0 (homogeneous pixel coordinates).
"""

from __future__ import annotations

import cv2
import numpy as np


def projection(camera) -> np.ndarray:
    """P = K [R | t] (3 x 4) of a ``Camera`` at its current pose: world mm -> homogeneous pixels."""
    camera.pose()  # a mounted camera follows its link first
    return camera.K @ camera.world_to_cam[:3]


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def normalized(F: np.ndarray) -> np.ndarray:
    """F scaled to unit Frobenius norm with its largest-magnitude entry positive (F is only
    defined up to scale and sign)."""
    F = np.asarray(F, float) / np.linalg.norm(F)
    return F * np.sign(F.flat[np.argmax(np.abs(F))])


def fundamental_from_projections(P1: np.ndarray, P2: np.ndarray) -> np.ndarray:
    """F = [e2]x P2 P1⁺ with e2 = P2 C1, C1 the centre of camera 1 (the null vector of P1)."""
    P1, P2 = np.asarray(P1, float), np.asarray(P2, float)
    if P1.shape != (3, 4) or P2.shape != (3, 4):
        raise ValueError(f"projection matrices: got {P1.shape} and {P2.shape}, expected 3 x 4 each")
    centre = np.linalg.svd(P1)[2][-1]
    epipole = P2 @ centre
    if np.linalg.norm(epipole) < 1e-12 * np.linalg.norm(P2):
        raise ValueError("the two cameras share their centre: no epipolar geometry")
    return normalized(_skew(epipole) @ P2 @ np.linalg.pinv(P1))


def fundamental_from_matches(x1, x2, method: int = cv2.FM_8POINT) -> np.ndarray:
    """F re-estimated from >= 8 pixel correspondences (n x 2 each) by ``cv2.findFundamentalMat``."""
    x1, x2 = (np.asarray(x, np.float64).reshape(-1, 2) for x in (x1, x2))
    if len(x1) != len(x2) or len(x1) < 8:
        raise ValueError(f"correspondences: got {len(x1)} and {len(x2)} points, expected the same number, >= 8")
    F, _ = cv2.findFundamentalMat(x1, x2, method)
    if F is None or F.shape != (3, 3):
        raise ValueError("cv2.findFundamentalMat found no fundamental matrix (degenerate correspondences?)")
    return normalized(F)


def epipolar_distance(F: np.ndarray, x1, x2) -> np.ndarray:
    """Per correspondence, the symmetric distance (px) of each point to the other's epipolar line."""
    h1, h2 = (np.c_[np.asarray(x, float).reshape(-1, 2), np.ones(len(np.asarray(x).reshape(-1, 2)))] for x in (x1, x2))
    l2, l1 = h1 @ F.T, h2 @ F  # lines in image 2 and in image 1
    residual = np.abs(np.sum(h2 * l2, axis=1))
    return 0.5 * residual * (1 / np.hypot(l2[:, 0], l2[:, 1]) + 1 / np.hypot(l1[:, 0], l1[:, 1]))
