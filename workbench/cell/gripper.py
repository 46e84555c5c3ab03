"""Parallel gripper on a manipulator's palm: two servoed fingers plus a grasp constraint.

Closing drives both fingers inwards with a capped force (the grip force). Once both fingers touch
the same part, a fixed constraint holds it to the palm at the pose it was grasped in, the fingers
hold where they are and stop colliding with it: friction grasps in Bullet slip under insertion
loads (and a squeezed part fights the constraint), a real gripper's do not. Opening undoes it.
"""

from __future__ import annotations

import math

import pybullet as p

from workbench.cell.weld import weld


class Gripper:
    def __init__(self, manipulator, cfg, effective_masses: list[float]):
        self.m, self.cfg = manipulator, cfg
        self.k = cfg.grip_force / 1.0  # reaches the grip force 1 mm before closing fully
        self.d = [2.0 * math.sqrt(self.k * m) for m in effective_masses]
        self.closed = False
        self.grasped: str | None = None
        self._constraint = None
        self.parts: dict[str, int] = {}  # name -> body, set by the cell
        self._ref = [cfg.stroke] * 2
        self._hold: list[float] | None = None  # finger positions while a part is held

    def close(self) -> None:
        self.closed = True

    def open(self) -> None:
        self.closed = False
        if self._constraint is not None:
            p.removeConstraint(self._constraint, physicsClientId=self.m.client)
            self._collide(self.parts[self.grasped], True)
            self._constraint, self.grasped, self._hold = None, None, None

    def hold(self, name: str, radius: float, rigid: bool = False) -> None:
        """Start out holding a part that has been placed between the fingers: fingers closed on
        its ``radius`` (mm), the grasp constraint made; a ``rigid`` part (a link of the chain, see
        ``PartConfig.hold``) needs none, and opening the fingers does not let it go."""
        for finger in self.m.finger_links:
            p.resetJointState(self.m.body, finger, radius, physicsClientId=self.m.client)
        self.closed = True
        self._ref = [radius] * 2
        if rigid:
            self.grasped, self._hold = name, [radius] * 2
        else:
            self._attach(name, self.parts[name])

    def _collide(self, body: int, enable: bool) -> None:
        """Collisions between the palm and fingers and a part (one rigid body)."""
        for link in [self.m.palm_link, *self.m.finger_links]:
            p.setCollisionFilterPair(self.m.body, body, link, -1, int(enable), physicsClientId=self.m.client)

    @property
    def done(self) -> bool:
        q, _ = self.m.joint_positions()
        fingers = q[self.m.finger_start:]
        if self.closed:
            return self.grasped is not None or max(fingers) < 0.05
        return min(fingers) > self.cfg.stroke - 0.05

    def width(self) -> float:
        """Distance between the finger faces, mm."""
        q, _ = self.m.joint_positions()
        return float(sum(q[self.m.finger_start:]))

    def update(self, q, qd, ff) -> list[float]:
        target = -1.0 if self.closed else self.cfg.stroke
        step = self.cfg.max_velocity * self.m.dt
        forces = []
        for i in range(2):
            if self._hold is not None:
                self._ref[i] = self._hold[i]
            else:
                self._ref[i] += max(-step, min(step, target - self._ref[i]))
            f = self.k * (self._ref[i] - q[i]) - self.d[i] * qd[i] + ff[i]
            forces.append(max(-self.cfg.grip_force, min(self.cfg.grip_force, f)))
        return forces

    def after_step(self) -> None:
        if not self.closed or self.grasped is not None:
            return
        for name, body in self.parts.items():
            touching = [p.getContactPoints(self.m.body, body, linkIndexA=f, physicsClientId=self.m.client)
                        for f in self.m.finger_links]
            if all(touching):
                self._attach(name, body)
                return

    def _attach(self, name: str, body: int) -> None:
        self._constraint = weld(self.m.client, self.m.body, self.m.palm_link, body)
        self.grasped = name
        self._collide(body, False)
        q, _ = self.m.joint_positions()
        self._hold = list(q[self.m.finger_start:])
