"""Image-Jacobian visual controllers (seed 001, section V.C, after its ref. [30]): the lower
controllers that track the image-feature references an action sends.

Both work in stepping mode: from the current features and the reference, one relative move of the
manipulator. The Jacobians come from the cameras' calibration (projection matrices) and, for the
attitude, the manipulator's forward kinematics: nothing is estimated from the scene.
"""

from __future__ import annotations

import cv2
import numpy as np

from workbench.cell.kinematics import Kinematics
from workbench.vision.features import fold_theta


def project(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    h = P @ np.r_[X, 1.0]
    return h[:2] / h[2]


def triangulate(P1, P2, x1, x2) -> np.ndarray:
    """The world point (mm) seen at pixel x1 in image 1 and x2 in image 2 (linear DLT)."""
    X = cv2.triangulatePoints(np.asarray(P1, float), np.asarray(P2, float),
                              np.asarray(x1, float).reshape(2, 1), np.asarray(x2, float).reshape(2, 1))
    return X[:3, 0] / X[3, 0]


def image_jacobian(Ps, X) -> np.ndarray:
    """d[u1, v1, u2, v2] / d[x, y, z] (px per mm) of a world point X in the cameras Ps."""
    rows = []
    for P in Ps:
        h = P @ np.r_[X, 1.0]
        rows += [(P[0, :3] * h[2] - P[2, :3] * h[0]) / h[2] ** 2, (P[1, :3] * h[2] - P[2, :3] * h[1]) / h[2] ** 2]
    return np.array(rows)


def axis_angles(Ps, X, direction) -> np.ndarray:
    """Image angle θ (deg, folded to (0, 180]) of a line through X along ``direction`` per camera."""
    out = []
    for P in Ps:
        a, b = project(P, X), project(P, X + direction)
        out.append(fold_theta(b - a))
    return np.array(out)


class PositionController:
    """Moves object 1's manipulator so that its end's image positions go to the reference:
    Δx = gain · J⁺ (ref - measured), J at the point triangulated from the measurement."""

    def __init__(self, P1, P2, gain: float = 1.0):
        self.Ps, self.gain = (np.asarray(P1, float), np.asarray(P2, float)), float(gain)

    def step(self, measured, reference) -> np.ndarray:
        measured, reference = np.asarray(measured, float), np.asarray(reference, float)
        X = triangulate(*self.Ps, measured[:2], measured[2:])
        J = image_jacobian(self.Ps, X)
        return self.gain * np.linalg.lstsq(J, reference - measured, rcond=None)[0]

    def image_motion(self, measured, step) -> np.ndarray:
        """Where a move ``step`` (mm) takes object 1's end in the images: Δ[u1, v1, u2, v2] px."""
        measured = np.asarray(measured, float)
        X = triangulate(*self.Ps, measured[:2], measured[2:])
        return np.r_[[project(P, X + np.asarray(step, float)) - project(P, X) for P in self.Ps]].ravel()


class AttitudeController:
    """Turns object 2's rotation axes so that its axis angles in the two images go to the
    reference: Δq = gain · J⁻¹ (ref - measured), J = dθ/dq by finite differences of the
    manipulator's forward kinematics at its current axis positions ``q`` (deg)."""

    def __init__(self, P1, P2, manipulator_cfg, axes=("rx", "ry"), gain: float = 1.0):
        self.Ps, self.gain = (np.asarray(P1, float), np.asarray(P2, float)), float(gain)
        self.kin = Kinematics(manipulator_cfg)
        self.axes = [list(manipulator_cfg.axes).index(a) for a in axes]

    def _angles(self, q, X) -> np.ndarray:
        _, rot = self.kin.forward(q)
        return axis_angles(self.Ps, X, rot[:, 2])

    def step(self, q, point, measured, reference, delta: float = 0.01) -> np.ndarray:
        q, point = np.asarray(q, float), np.asarray(point, float)
        base = self._angles(q, point)
        J = np.empty((2, len(self.axes)))
        for j, i in enumerate(self.axes):
            dq = q.copy()
            dq[i] += delta
            J[:, j] = (self._angles(dq, point) - base) / delta
        error = np.asarray(reference, float) - np.asarray(measured, float)
        return self.gain * np.linalg.lstsq(J, error, rcond=None)[0]

    def image_motion(self, q, point, dq) -> np.ndarray:
        """Where turning the axes by ``dq`` (deg, as ``step`` returns) from ``q`` takes a world point
        ``point`` (mm) held by the manipulator: Δ[u1, v1, u2, v2] px (forward kinematics)."""
        q, point = np.asarray(q, float), np.asarray(point, float)
        moved = q.copy()
        moved[self.axes] += np.asarray(dq, float)
        (p0, r0), (p1, r1) = self.kin.forward(q), self.kin.forward(moved)
        X = p1 + r1 @ r0.T @ (point - p0)
        return np.r_[[project(P, X) - project(P, point) for P in self.Ps]].ravel()
