"""Run AMP scripts on a cell: each instruction commands the modules it names (seed 000, Table 1)
and steps the cell until it is done; every executed instruction is reported to ``emit``.

The cell's ``amp`` config says which manipulator is the robot, which <manipulator>/<axis> each
axis number drives, what each IO device switches, which lights and cameras the image programs use
and whose force sensor ForceControlAxis reads. Points are [x, y, z, yaw] in mm/deg, in the world
or, with frame ``vision``, relative to the part pose the last ``ImageProcessing tray_pose`` found.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from workbench.cell.kinematics import Kinematics
from workbench.errors import ConfigError
from workbench.experiments.amp_hmm import imaging
from workbench.experiments.amp_hmm.errors import InstructionFailed, InstructionTimeout
from workbench.experiments.amp_hmm.language import Instruction, Point
from workbench.units import wrap_deg

SETTLE_S = 0.05  # s a camera waits after a light change, and an image program takes
SWITCH_S = 0.2  # s a screwdriver takes to spin up or stop


@dataclass
class Vision:
    """What the image programs saw last (the inputs of RobotAdjusting and AdjustWithResult)."""

    part: dict | None = None  # tray_pose: x_mm, y_mm, yaw_deg, score
    error: dict | None = None  # pose_error: dx_mm, dy_mm, dyaw_deg, scores
    templates: dict = field(default_factory=dict)  # tray | upper | lower -> vision.Template
    tray_yaw: float = 0.0  # deg, the target part's yaw when its tray template was taught


class Executor:
    def __init__(self, cell, tick: Callable[[], None], emit: Callable[[dict], None] | None = None,
                 points: dict[str, Point] | None = None, timeout: float = 30.0, symmetry: float = 360.0):
        self.cell, self.tick, self.emit = cell, tick, emit or (lambda payload: None)
        self.amp = cell.cfg.amp
        if not self.amp.robot or self.amp.robot not in cell.manipulators:
            raise ConfigError("cell.amp.robot", f"got {self.amp.robot!r}, expected a manipulator: "
                              + ", ".join(cell.manipulators))
        self.robot = cell.manipulators[self.amp.robot]
        self.kinematics = Kinematics(cell.cfg.manipulators[self.amp.robot])
        self.points = dict(points or {})
        self.timeout, self.symmetry = timeout, symmetry
        self.vision = Vision()
        self.target_part = self.basal_part = ""  # what the image programs look for

    # -- addressing ---------------------------------------------------------------------------
    def axis(self, number: int):
        where = self.amp.axes.get(number)
        if where is None:
            raise InstructionFailed(f"axis {number} is not mapped in cell.amp.axes")
        manipulator, axis = where.split("/")
        m = self.cell.manipulators[manipulator]
        return m, axis, m.servo(axis)

    def camera(self, role: str):
        """The camera an image program uses for ``role`` (tray, upper, lower: cell.amp.cameras)."""
        return self.cell.cameras[self.amp.cameras[role]]

    _camera = camera  # the former name (tests/test_executor.py)

    # -- running ------------------------------------------------------------------------------
    def wait(self, done: Callable[[], bool], seconds: float | None = None) -> bool:
        """Step until ``done()`` (True) or the timeout (False)."""
        for _ in range(int(round((seconds or self.timeout) / self.cell.dt))):
            self.tick()
            if done():
                return True
        return False

    def execute(self, instruction: Instruction, index: int = 0, source: str = "") -> dict:
        start = self.cell.time
        outcome, error, result = "ok", "", {}
        try:
            result = getattr(self, "_" + instruction.name)(**instruction.args) or {}
        except InstructionFailed as exc:
            outcome, error = exc.outcome, str(exc)
        record = instruction.message(index, source, start, self.cell.time, outcome, result, error)
        self.emit(record)
        return record

    def _until(self, done: Callable[[], bool], what: str) -> None:
        if not self.wait(done):
            raise InstructionTimeout(f"{what} timed out after {self.timeout} s")

    # -- the instructions ---------------------------------------------------------------------
    def _point(self, name: str) -> tuple[np.ndarray, float]:
        if name not in self.points:
            raise InstructionFailed(f"unknown point {name!r}; taught points: {', '.join(sorted(self.points))}")
        pt = self.points[name]
        xyz, yaw = np.asarray(pt.xyz, float), pt.yaw
        if pt.frame == "vision":
            part = self.vision.part
            if part is None:
                raise InstructionFailed(f"point {name!r} is relative to the part found by ImageProcessing "
                                        "tray_pose, which has not run")
            c, s = math.cos(math.radians(part["yaw_deg"])), math.sin(math.radians(part["yaw_deg"]))
            xyz = np.array([part["x_mm"] + c * xyz[0] - s * xyz[1], part["y_mm"] + s * xyz[0] + c * xyz[1], xyz[2]])
            yaw = self._grip_yaw(part["yaw_deg"] + yaw)
        return xyz, yaw

    def _grip_yaw(self, yaw: float) -> float:
        """The yaw equivalent under the part's symmetry nearest the robot's current yaw."""
        current = self.kinematics.pose(self._robot_targets())[3]
        return current + wrap_deg(yaw - current, self.symmetry)

    def _robot_targets(self) -> list[float]:
        return [s.to_config_units(s.target) for s in self.robot.servos]

    def _move_robot(self, xyz, yaw, speed) -> None:
        try:
            targets = self.kinematics.solve(xyz, yaw, self._robot_targets())
        except ValueError as exc:
            raise InstructionFailed(str(exc)) from None
        self.robot.move(speed_scale=(speed or 100.0) / 100.0, **targets)
        self._until(lambda: self.robot.idle and self.robot.settled(), "RobotMove")

    def _RobotMove(self, point: str, speed: float | None = None) -> dict:
        xyz, yaw = self._point(point)
        self._move_robot(xyz, yaw, speed)
        return {"tcp_mm": [round(float(v), 4) for v in self.robot.tcp()]}

    def _RobotAdjusting(self) -> dict:
        """Above the part tray_pose found, at the current height, the gripper turned to the part."""
        part = self.vision.part
        if part is None:
            raise InstructionFailed("RobotAdjusting needs a result of ImageProcessing tray_pose")
        z = self.kinematics.forward(self._robot_targets())[0][2]
        self._move_robot((part["x_mm"], part["y_mm"], z), self._grip_yaw(part["yaw_deg"]), None)
        return {"tcp_mm": [round(float(v), 4) for v in self.robot.tcp()]}

    def _AxisMove(self, axis: int, position: float, speed: float | None = None) -> dict:
        m, name, servo = self.axis(axis)
        m.move(speed_scale=(speed or 100.0) / 100.0, **{name: position})
        self._until(lambda: servo.done and m.settled(), f"AxisMove {axis}")
        return {"position": servo.to_config_units(servo.target)}

    def _IO(self, device: str, state: bool) -> dict:
        where = self.amp.io.get(device)
        if where in self.cell.manipulators:
            gripper = self.cell.manipulators[where].gripper
            gripper.close() if state else gripper.open()
            self._until(lambda: gripper.done, f"IO {device}")
            if state and gripper.grasped is None:
                raise InstructionFailed(f"IO {device} on: the gripper closed on nothing")
            return {"holding": gripper.grasped or ""}
        if where in self.cell.fixtures:
            fixture = self.cell.fixtures[where]
            if state:
                clamped = fixture.clamp()
                if not clamped:
                    raise InstructionFailed(f"IO {device} on: no part on the fixture to clamp")
            else:
                fixture.release()
            self.wait(lambda: False, SWITCH_S)
            return {"holding": ",".join(sorted(fixture.clamped))}
        if where in self.cell.switches:
            self.cell.switches[where] = state
            self.wait(lambda: False, SWITCH_S)
            return {"on": state}
        raise InstructionFailed(f"IO device {device!r} is not mapped in cell.amp.io")

    def _LightSource(self, light: str, intensity: float) -> dict:
        name = self.amp.lights.get(light)
        if name not in self.cell.lights:
            raise InstructionFailed(f"light {light!r} is not mapped in cell.amp.lights")
        self.cell.lights[name].set(intensity)
        self.wait(lambda: False, SETTLE_S)
        return {"intensity": intensity}

    def _ImageProcessing(self, program: str) -> dict:
        result = getattr(imaging, program)(self)
        self.wait(lambda: False, SETTLE_S)
        return result

    def _AdjustWithResult(self) -> dict:
        """The MAM moves the basal part by minus the pose error: translation and rotation at once
        (a rotation about the stage's axis also shifts an off-axis part: measure again)."""
        error = self.vision.error
        if error is None:
            raise InstructionFailed("AdjustWithResult needs a result of ImageProcessing pose_error")
        moves = {}
        for number, delta in zip((1, 2, 3), (-error["dx_mm"], -error["dy_mm"], -error["dyaw_deg"])):
            m, name, servo = self.axis(number)
            moves[number] = (m, name, servo, servo.to_config_units(servo.target) + delta)
        for m, name, servo, value in moves.values():
            m.move(**{name: value})
        stages = {m for m, _, _, _ in moves.values()}
        self._until(lambda: all(m.settled(0.0005) for m in stages), "AdjustWithResult")
        self.vision.error = None  # used up: the next adjustment needs a new measurement
        return {"moved": {str(k): round(v[3], 5) for k, v in moves.items()}}

    def _ForceControlAxis(self, axis: int, position: float, force_min: float, force_max: float,
                          speed: float | None = None) -> dict:
        """Advance the axis towards ``position`` while the contact force (N, tared at the start)
        stays in [force_min, force_max]: full speed below the band, slowing through it, backing
        off above it. Fails when the band stops all progress for a second."""
        m, name, servo = self.axis(axis)
        sensor = self.cell.manipulators[self.amp.force_sensor].sensor
        tare = sensor.filtered[2]
        goal = servo.quantize(position * servo.scale)
        rate = servo.vmax * (speed or 10.0) / 100.0 * self.cell.dt
        ref, peak = servo.target, 0.0
        best, stalled = ref, 0  # the furthest reference so far, steps since it last advanced
        direction = math.copysign(1.0, goal - ref) if goal != ref else 0.0
        for _ in range(int(round(self.timeout / self.cell.dt))):
            force = abs(sensor.filtered[2] - tare) * 1e-3  # mN -> N
            peak = max(peak, force)
            # full speed below the band, slowing through it, backing off above it (continuously)
            gain = 1.0 if force < force_min else max(-1.0, (force_max - force) / max(force_max - force_min, 1e-9))
            new = ref + direction * gain * rate
            new = min(new, goal) if direction > 0 else max(new, goal)
            if direction * (new - best) > servo.resolution:
                best, stalled = new, 0
            else:
                stalled += 1
            ref = new
            servo.move_to(ref, speed=servo.vmax)
            self.tick()
            if abs(ref - goal) < servo.resolution and servo.done:
                return {"peak_force_n": round(float(peak), 4), "final_force_n": round(float(force), 4)}
            if stalled * self.cell.dt > 1.0:
                break
        raise InstructionFailed(f"ForceControlAxis {axis} stopped short of {position} (force band "
                                f"[{force_min}, {force_max}] N, peak {peak:.3g} N)")

