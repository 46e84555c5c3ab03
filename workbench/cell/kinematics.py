"""Forward and inverse kinematics of a manipulator chain, from its config alone.

The chain is built exactly as ``Manipulator`` builds the PyBullet multibody: each axis frame sits
at ``offset`` in its parent's frame and moves along (prismatic) or about (revolute) ``axis``; the
palm hangs below the last axis, the tool centre point (TCP) between the fingers below the palm.
``solve`` finds axis positions for a TCP position and yaw by damped least squares from a start
configuration, so the answer is the nearest one (a redundant chain keeps still what it can).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def _rotation(axis, angle: float) -> np.ndarray:
    axis = np.asarray(axis, float)
    return Rotation.from_rotvec(axis / np.linalg.norm(axis) * angle).as_matrix()


class Kinematics:
    def __init__(self, cfg):
        self.base = np.asarray(cfg.base, float)
        self.base_rot = Rotation.from_euler("xyz", cfg.base_rpy, degrees=True).as_matrix()
        self.axes = list(cfg.axes.values())
        self.names = list(cfg.axes)
        self.revolute = np.array([a.type == "revolute" for a in self.axes])
        self.limits = np.array([a.limits for a in self.axes], float)
        last = self.axes[-1]
        tool = np.zeros(3)
        g, ft = cfg.gripper, cfg.ft_sensor
        if g is not None or ft is not None:
            palm = g.palm_size if g is not None else ft.flange_size
            tool[2] -= (last.size[2] + palm[2]) / 2
            if g is not None:
                tool[2] -= (g.palm_size[2] + g.finger_size[2]) / 2
        self.tool = tool  # TCP in the last axis frame

    def forward(self, q_config) -> tuple[np.ndarray, np.ndarray]:
        """TCP position (mm) and rotation matrix for axis positions in config units (mm, deg)."""
        pos, rot = self.base.copy(), self.base_rot.copy()
        for a, q, rev in zip(self.axes, q_config, self.revolute):
            pos = pos + rot @ np.asarray(a.offset, float)
            if rev:
                rot = rot @ _rotation(a.axis, np.radians(q))
            else:
                pos = pos + rot @ (np.asarray(a.axis, float) / np.linalg.norm(a.axis) * q)
        return pos + rot @ self.tool, rot

    def pose(self, q) -> np.ndarray:
        """TCP (x, y, z mm, world yaw deg) for axis positions in config units."""
        pos, rot = self.forward(q)
        return np.r_[pos, np.degrees(np.arctan2(rot[1, 0], rot[0, 0]))]

    def solve(self, position, yaw: float | None, q0, tol: float = 1e-5, iterations: int = 200) -> dict[str, float]:
        """Axis targets (config units) that put the TCP at ``position`` (mm) with world ``yaw`` (deg,
        None = any), starting from ``q0``; ValueError when out of reach or beyond the limits."""
        target = np.r_[np.asarray(position, float), 0.0 if yaw is None else yaw]
        weights = np.array([1.0, 1.0, 1.0, 0.0 if yaw is None else 1.0])
        q = np.clip(np.asarray(q0, float), *self.limits.T)
        for _ in range(iterations):
            err = target - self.pose(q)
            err[3] = (err[3] + 180.0) % 360.0 - 180.0
            err *= weights
            if np.linalg.norm(err) < tol:
                return dict(zip(self.names, q.tolist()))
            jac = np.empty((4, len(q)))
            for i in range(len(q)):
                dq = np.zeros(len(q))
                dq[i] = 1e-4
                jac[:, i] = (self.pose(q + dq) - self.pose(q - dq)) / 2e-4
            jac *= weights[:, None]
            step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(4), err)
            q = np.clip(q + step, *self.limits.T)
        raise ValueError(f"no axis positions within the limits reach {target[:3].tolist()} mm, yaw {yaw} deg "
                         f"(residual {np.linalg.norm(err):.3g})")
