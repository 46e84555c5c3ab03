"""Axis servo: an online trapezoidal reference tracked by an explicit spring-damper.

PyBullet's POSITION_CONTROL motors fight contacts unphysically (a tilted peg gets forced into
the wall, forces read back are the motor caps), so every axis is driven in TORQUE_CONTROL with
``f = k (r - q) + d (ṙ - q̇) + gravity feed-forward``, saturated at ``max_force``.
"""

from __future__ import annotations

import math

import numpy as np


class AxisServo:
    """One axis. Units inside are mm or rad; ``scale`` converts from the config's mm or deg."""

    def __init__(self, name: str, cfg, effective_mass: float):
        self.name = name
        self.revolute = cfg.type == "revolute"
        s = math.radians(1.0) if self.revolute else 1.0
        self.scale = s
        self.lower, self.upper = (v * s for v in cfg.limits)
        self.vmax = cfg.max_velocity * s
        self.amax = cfg.max_acceleration * s
        self.resolution = cfg.resolution * s
        self.k = cfg.stiffness
        self.d = 2.0 * cfg.damping_ratio * math.sqrt(cfg.stiffness * effective_mass)
        self.max_force = cfg.max_force
        self.ref = self.target = self.quantize(cfg.home * s)
        self.ref_vel = 0.0
        self.speed = self.vmax

    def quantize(self, value: float) -> float:
        return round(value / self.resolution) * self.resolution

    def move_to(self, target: float, speed: float | None = None) -> None:
        """Command a position (internal units); clipped to the limits, rounded to the resolution."""
        self.target = self.quantize(float(np.clip(target, self.lower, self.upper)))
        self.speed = self.vmax if speed is None else min(float(speed), self.vmax)

    def hold(self) -> None:
        """Stop where the reference is now (decelerating within the limits)."""
        self.target = self.quantize(self.ref)

    @property
    def done(self) -> bool:
        return self.ref == self.target and self.ref_vel == 0.0

    def update(self, dt: float, q: float, qd: float, feed_forward: float) -> float:
        """Advance the reference one step and return the joint force/torque to apply."""
        error = self.target - self.ref
        stop_speed = math.sqrt(2.0 * self.amax * abs(error))
        wanted = math.copysign(min(self.speed, stop_speed), error)
        dv = self.amax * dt
        self.ref_vel += min(dv, max(-dv, wanted - self.ref_vel))
        self.ref += self.ref_vel * dt
        if abs(error) <= max(abs(self.ref_vel) * dt, self.resolution / 2) and abs(wanted) < self.amax * dt:
            self.ref, self.ref_vel = self.target, 0.0
        force = self.k * (self.ref - q) + self.d * (self.ref_vel - qd) + feed_forward
        return min(self.max_force, max(-self.max_force, force))

    def to_config_units(self, value: float) -> float:
        return value / self.scale

    def encoder(self, q: float) -> float:
        """The position the axis reports: the joint position rounded to the resolution."""
        return self.quantize(q)
