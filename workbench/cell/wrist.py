"""A passive compliant wrist: two revolute joints (about the last axis frame's x and y) between a
manipulator's last axis and its palm, each a torsion spring-damper, ``τ = -k θ - c θ̇``, with
c = 2 ζ √(k I) for the inertia I the joint carries. A tool tilted against a bore's wall turns
about it and slides in where a rigid one jams (the remote-centre-compliance idea, with the pivot
at the palm's top face).

The spring is explicit (a joint torque each step), so it is stable while √(k / I) dt stays small:
the build refuses a stiffness that would make it ring at the cell's time step."""

from __future__ import annotations

import math

from workbench.errors import ConfigError

MAX_OMEGA_DT = 0.5  # √(k / I) dt: a critically damped explicit spring is stable to ~0.8


class CompliantWrist:
    """The two joints' torques from their angles and rates (rad, rad/s)."""

    AXES = (("wrist_rx", (1.0, 0.0, 0.0)), ("wrist_ry", (0.0, 1.0, 0.0)))

    def __init__(self, key: str, cfg, inertias: list[float], dt: float):
        if not cfg.stiffness > 0:
            raise ConfigError(f"{key}.stiffness", f"got {cfg.stiffness}, expected > 0 mN·mm/rad")
        worst = max(math.sqrt(cfg.stiffness / i) * dt for i in inertias)
        if worst > MAX_OMEGA_DT:
            most = min(inertias) * (MAX_OMEGA_DT / dt) ** 2
            raise ConfigError(f"{key}.stiffness", f"got {cfg.stiffness:g}, unstable at dt = {dt:g} s for the "
                              f"{min(inertias):.3g} kg·mm² it turns: expected at most {most:.3g} mN·mm/rad")
        self.k = cfg.stiffness
        self.d = [2.0 * cfg.damping_ratio * math.sqrt(cfg.stiffness * i) for i in inertias]

    def torques(self, q, qd) -> list[float]:
        return [-self.k * a - d * w for a, w, d in zip(q, qd, self.d)]
