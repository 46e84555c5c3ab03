"""Scripted pick-and-insert teacher with seeded variation of the part's start pose.

Phases: approach, descend, grip, lift, carry, align, insert, release, retract. Each phase issues
axis/IO commands and lets the cell run until they are done (or its timeout fails the demo).
The teacher reads the part poses from the simulator, like a teacher who can see the cell.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from workbench.errors import ConfigError, DemoFailed
from workbench.units import wrap_deg

PHASES = ("approach", "descend", "grip", "lift", "carry", "align", "insert", "release", "retract")


class PickAndInsert:
    def __init__(self, cell, cfg, rng: np.random.Generator):
        for key in ("manipulator", "part", "target"):
            name = getattr(cfg, key)
            pool = cell.manipulators if key == "manipulator" else cell.parts
            if name not in pool:
                raise ConfigError(f"demo.{key}", f"got {name!r}, expected one of: {', '.join(pool)}")
        self.cell, self.cfg, self.rng = cell, cfg, rng
        self.m = cell.manipulators[cfg.manipulator]
        if self.m.gripper is None or self.m.sensor is None:
            raise ConfigError("demo.manipulator", f"{cfg.manipulator!r} needs a gripper and an ft_sensor")
        self.part, self.hole = cell.parts[cfg.part], cell.parts[cfg.target]
        nominal = np.asarray(self.part.cfg.position, float)
        jitter = rng.uniform(-cfg.start_jitter_xy, cfg.start_jitter_xy, 2)
        self.start_xy = nominal + jitter
        self.start_yaw = self.part.cfg.yaw + rng.uniform(-cfg.start_jitter_yaw, cfg.start_jitter_yaw)
        self.part.place(self.start_xy, self.start_yaw)
        cell.reset_clock()
        self.align_error = rng.normal(0.0, cfg.align_error_std, 2)
        self.symmetry = 90.0 if self.part.cfg.shape == "box" else 360.0
        self.result: dict = {}

    # -- helpers -----------------------------------------------------------------------------
    def _run(self, phase: str, tick: Callable[[], None], until: Callable[[], bool] | None = None) -> None:
        limit = int(round(self.cfg.phase_timeout / self.cell.dt))
        done = until or (lambda: self.m.idle)
        for _ in range(limit):
            tick()
            if done():
                return
        raise DemoFailed(f"phase {phase} did not finish within {self.cfg.phase_timeout} s")

    def _tcp_move(self, xyz=None, rz=None, speed_scale: float = 1.0) -> None:
        targets = self.m.cartesian(xyz) if xyz is not None else {}
        if rz is not None:
            targets["rz"] = rz
        self.m.move(speed_scale=speed_scale, **targets)

    def _part_xy_in_tcp(self) -> np.ndarray:
        return np.asarray(self.part.pose()[0][:2]) - self.m.tcp()[:2]

    def _rz(self) -> float:
        return self.m.servo("rz").to_config_units(self.m.servo("rz").target)

    # -- the demonstration --------------------------------------------------------------------
    def run(self, tick: Callable[[], None], phase: Callable[[str], None], emit=None) -> dict:
        """Drive the cell; ``tick`` steps (and records) it once, ``phase`` announces a phase
        (``emit(topic, payload)`` would log more; this teacher has nothing else to say)."""
        cfg, m = self.cfg, self.m
        safe = self.cell.table_top + cfg.safe_height
        part_top = self.part.top
        grip_z = part_top - cfg.grip_depth
        # fingers face the part's sides: the equivalent yaw nearest the current rz
        grip_rz = self._rz() + wrap_deg(self.start_yaw - self._rz(), self.symmetry)

        phase("approach")
        self._tcp_move([*self.start_xy, safe], rz=grip_rz)
        self._run("approach", tick)
        self._tcp_move([*self.start_xy, part_top + cfg.approach_clearance])
        self._run("approach", tick)

        phase("descend")
        self._tcp_move([*self.start_xy, grip_z], speed_scale=0.5)
        self._run("descend", tick)

        phase("grip")
        m.gripper.close()
        self._run("grip", tick, until=lambda: m.gripper.grasped is not None)
        tcp_above_bottom = m.tcp()[2] - (self.part.top - self.part.spec.extra["height"])

        phase("lift")
        self._tcp_move([*m.tcp()[:2], safe])
        self._run("lift", tick)

        phase("carry")
        hole_xy = np.asarray(self.hole.pose()[0][:2])
        align_rz = self._rz() + wrap_deg(self.hole.yaw() - self.part.yaw(), self.symmetry)
        self._tcp_move([*(hole_xy - self._part_xy_in_tcp()), safe], rz=align_rz)
        self._run("carry", tick)

        phase("align")
        entry = self.hole.top + 1.0 + tcp_above_bottom
        target_xy = hole_xy - self._part_xy_in_tcp() + self.align_error
        self._tcp_move([*target_xy, entry], speed_scale=0.5)
        self._run("align", tick)

        phase("insert")
        sensor = m.sensor
        tare = sensor.filtered.copy()
        bottom = self.cell.table_top + tcp_above_bottom - 1.0  # 1 mm past the table: a guarded move
        speed = cfg.insert_speed / m.servo("z").vmax
        self._tcp_move([*target_xy, bottom], speed_scale=speed)
        contact = lambda: (sensor.filtered[2] - tare[2]) * 1e-3 > cfg.insert_force
        self._run("insert", tick, until=lambda: contact() or m.idle)
        for axis in m.axis_names:
            m.servo(axis).hold()
        self._run("insert", tick)
        peak = float((sensor.filtered[2] - tare[2]) * 1e-3)

        phase("release")
        m.gripper.open()
        self._run("release", tick)

        phase("retract")
        self._tcp_move([*m.tcp()[:2], safe])
        self._run("retract", tick)

        (px, py, pz), _ = self.part.pose()
        depth = self.hole.top - (pz - self.part.spec.extra["bottom_offset"])
        lateral = float(np.hypot(px - hole_xy[0], py - hole_xy[1]))
        self.result = {"inserted": bool(depth > 0.9 * self.hole.spec.extra["height"]),
                       "depth_m": float(depth) * 1e-3, "lateral_error_m": lateral * 1e-3,
                       "contact_force_n": peak,
                       "start_xy_m": [float(v) * 1e-3 for v in self.start_xy],
                       "start_yaw_deg": float(self.start_yaw)}
        self.result["outcome"] = "success" if self.result["inserted"] else "failed"
        return self.result
