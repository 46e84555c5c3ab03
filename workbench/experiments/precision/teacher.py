"""Seed 001's demonstrations by Algorithm 1 on the precision cell: a scripted teacher steps the
manipulators (stepping mode: one small move, wait, look) while its selective attention selects
what is recorded; every change of attention closes a skill segment and opens the next.

The teacher sees what a person sees through the microscopes: the objects' true poses, with a
little perception noise; what is *recorded* is what the workbench's vision extracts from the
recorded images (and the encoders, the force sensor, the IO), as Algorithm 1 reads the sensing
system.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p

from workbench.errors import ConfigError, DemoFailed
from workbench.experiments.precision.actions import IMAGE
from workbench.experiments.precision.attention import AttentionLog, Stage
from workbench.vision.features import end_geometry
from workbench.vision.objects import TwoViews

# Fig. 7 (the figure's text is partly unreadable: stages 5, 8 and 9 are our reading of a glue
# sub-skill between the paper's stages 6 and 7, which it describes in section VII.B.6)
SLEEVE_CAVITY = (
    Stage("pose alignment", IMAGE, ("m1", "m3"), ("sleeve", "cavity")),
    Stage("compliant insertion", ("m", "f"), ("m1",)),
    Stage("release object 1", ("grip",), ("gripper1",)),
    Stage("move out", ("m", "f"), ("m1",)),
    Stage("purge needle", ("glue",), ("glue",)),
    Stage("needle alignment", IMAGE, ("m2",), ("needle", "sleeve")),
    Stage("needle descent", ("m", "f"), ("m2",)),
    Stage("glue dispensing", ("glue",), ("glue",)),
    Stage("needle move out", ("m", "f"), ("m2",)),
)
COIL_CYLINDER = (
    Stage("pose alignment", IMAGE, ("m1",), ("coil", "magnet")),
    Stage("compliant insertion", ("m", "f"), ("m1",)),
)
SLEEVE_INSERTION = (  # the compliant insertion on its own, from an aligned start (section VII.B.4-5)
    Stage("compliant insertion", ("m", "f"), ("m1",), ("sleeve", "cavity")),
)
TASKS = {"sleeve_cavity": SLEEVE_CAVITY, "coil_cylinder": COIL_CYLINDER, "sleeve_insertion": SLEEVE_INSERTION}
VIEWS = ("side", "mid")  # image 1, image 2 of the state
FORCE_SENSOR = "m3"


def sensor_reading(cell) -> np.ndarray:
    """The force the sensor on manipulator 3 reads (tool side on sensor, mN), in world axes."""
    m = cell.manipulators[FORCE_SENSOR]
    orn = p.getLinkState(m.body, m.palm_link, computeForwardKinematics=1, physicsClientId=cell.client)[5]
    return np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3) @ np.asarray(m.sensor.filtered[:3])


def world_force(cell, tare) -> np.ndarray:
    """Force (N) the environment exerts on the moving object, in world axes: minus the sensor's
    reading less ``tare`` (its ``sensor_reading`` at the start of the run, nothing touching: the
    tool's weight, constant in world axes however manipulator 3 turns)."""
    return -(sensor_reading(cell) - tare) * 1e-3


def end_point(part, end: str) -> np.ndarray:
    """World position (mm) of a part's end face centre (bottom or top), from its pose."""
    return end_geometry(part, end)[0]


def view_images(cell, capture) -> list[np.ndarray]:
    """Image 1 and image 2 now: through the recorder (``capture``, so they are recorded) or rendered."""
    images = capture(VIEWS) if capture is not None else {v: cell.cameras[v].render(cell.lights) for v in VIEWS}
    return [images[v] for v in VIEWS]


def encoders(manipulator) -> np.ndarray:
    """The x, y, z axes' encoder readings (mm)."""
    q, _ = manipulator.joint_positions()
    return np.array([manipulator.servos[i].encoder(q[i]) for i in range(3)])


def inclination(cell, o1, o2) -> np.ndarray:
    """Object 1's true axis angle relative to object 2's in image 1 and image 2 (deg; 90 = parallel)."""
    truth = TwoViews([cell.cameras[v] for v in VIEWS]).truth(o1, o2)
    return 90.0 + np.array(truth["Id1"]) - np.array(truth["Id2"])


def set_attitude(cell, o1, o2, attitude, tolerance: float = 0.005) -> np.ndarray:
    """Turn object 2 on manipulator 3 (rx, ry) until object 1's inclination relative to it in the two
    views is ``attitude`` [side, mid] deg (Table II's settings A-E); returns the inclination reached.
    Newton steps on the 2x2 Jacobian of the two inclinations in (rx, ry), probed first."""
    m3 = cell.manipulators["m3"]
    now = inclination(cell, o1, o2)
    J = np.zeros((2, 2))
    for k, axis in enumerate(("rx", "ry")):
        move_by(m3, **{axis: 0.2})
        settle_all(cell)
        J[:, k] = (inclination(cell, o1, o2) - now) / 0.2
        move_by(m3, **{axis: -0.2})
        settle_all(cell)
    for _ in range(6):
        error = np.asarray(attitude, float) - inclination(cell, o1, o2)
        if np.abs(error).max() < tolerance:
            break
        move_by(m3, **dict(zip(("rx", "ry"), np.linalg.solve(J, error))))
        settle_all(cell)
    return inclination(cell, o1, o2)


def start_pose(cell, cfg, stage: Stage, rng: np.random.Generator, wide: bool, attitude=None) -> dict:
    """Put object 1 at a random start above object 2 (and tilt object 2 when manipulator 3 is
    one of the stage's controllers; or set object 1's inclination relative to object 2 to
    ``attitude``, or at random within ±start_attitude), settle, and restart the clock; returns the
    axis offsets."""
    o1, o2 = (cell.parts[n] for n in stage.objects)
    spread = cfg.start_xy_wide if wide else cfg.start_xy
    home_gap = end_point(o1, "bottom")[2] - end_point(o2, "top")[2]
    x0, y0 = cfg.start_offset
    start = {"x": x0 + rng.uniform(-spread, spread), "y": y0 + rng.uniform(-spread, spread),
             "z": rng.uniform(*cfg.start_gap) - home_gap}
    cell.manipulators[stage.controllers[0]].move(**start)
    if "m3" in stage.controllers:
        start |= {"rx": rng.uniform(-cfg.start_tilt, cfg.start_tilt), "ry": rng.uniform(-cfg.start_tilt, cfg.start_tilt)}
        cell.manipulators["m3"].move(rx=start["rx"], ry=start["ry"])
    settle_all(cell)
    if attitude is None and cfg.start_attitude > 0:
        attitude = 90.0 + rng.uniform(-cfg.start_attitude, cfg.start_attitude, 2)
    if attitude is not None:
        start["attitude"] = set_attitude(cell, o1, o2, attitude).tolist()
        # turning object 2 moved its end: object 1 back over it at the same offset
        error = end_point(o2, "top") + [start["x"], start["y"], start["z"] + home_gap] - end_point(o1, "bottom")
        move_by(cell.manipulators[stage.controllers[0]], **dict(zip("xyz", error)))
        settle_all(cell)
    cell.reset_clock()
    return start


def settle_all(cell) -> None:
    """Until every manipulator has arrived (a long start move takes seconds)."""
    for _ in range(20):
        cell.settle(0.5)
        if all(m.settled(0.0005) for m in cell.manipulators.values()):
            break


def wait_for(cell, tick, names, settle: float, limit: float = 2.0) -> None:
    """Stepping mode: tick until the named manipulators have made their step (references reached,
    at most ``limit`` s: a contact may hold an axis back), then ``settle`` s more."""
    for _ in range(int(limit / cell.dt)):
        if all(cell.manipulators[n].idle for n in names if n in cell.manipulators):
            break
        tick()
    for _ in range(int(settle / cell.dt)):
        tick()


def move_by(manipulator, **delta: float) -> None:
    """Command axes relative to their current targets (mm or deg)."""
    targets = {a: s.target / s.scale for a, s in zip(manipulator.axis_names, manipulator.servos)}
    manipulator.move(**{a: targets[a] + d for a, d in delta.items()})


class PrecisionTeacher:
    capture = None  # set by the recorder: renders and records the microscopes, returns the images

    def __init__(self, cell, cfg, rng: np.random.Generator, demo: int):
        self.cell, self.cfg, self.rng, self.demo = cell, cfg.precision, rng, demo
        c = self.cfg
        if c.task not in TASKS:
            raise ConfigError("precision.task", f"got {c.task!r}, expected one of {', '.join(TASKS)}")
        stages = TASKS[c.task]
        self.full = demo < c.full_demos
        self.stages = stages if self.full else stages[:1]
        self.gain = rng.uniform(*c.gain)
        self.tilt_gain = rng.uniform(*c.tilt_gain)
        self.start = start_pose(cell, c, stages[0], rng, wide=not self.full)
        self.vision = TwoViews([cell.cameras[v] for v in VIEWS])
        self.result: dict = {"task": c.task, "stages": [s.name for s in self.stages], "start": self.start}

    # -- geometry the teacher sees -----------------------------------------------------------
    _end = staticmethod(end_point)

    @staticmethod
    def _tilt(part) -> dict[str, float]:
        """The part's tilt (deg) about world x and y, i.e. what manipulator 3's rx and ry undo."""
        a = np.array(p.getMatrixFromQuaternion(part.pose()[1])).reshape(3, 3)[:, 2]
        return {"rx": math.degrees(math.atan2(-a[1], a[2])), "ry": math.degrees(math.atan2(a[0], a[2]))}

    # -- stepping ------------------------------------------------------------------------------
    def _wait(self, tick, names) -> None:
        wait_for(self.cell, tick, names, self.cfg.settle)

    def _m(self, name: str) -> list[float]:
        return (encoders(self.cell.manipulators[name]) * 1e-3).tolist()  # m

    def run(self, tick, phase, emit) -> dict:
        self.log = AttentionLog(emit, lambda: self.cell.time)
        self.tare = sensor_reading(self.cell)
        ok = True
        try:
            for stage in self.stages:
                phase(stage.name)
                self.log.attend(stage)
                handler = {"image_feature_guided": self._align, "force_constrained": self._force,
                           "grip": self._grip, "glue": self._glue}[stage.action_class]
                ok = handler(stage, tick) and ok
                if not ok:
                    break
        finally:
            self.log.close()
        self.result.update(inserted=bool(ok), outcome="success" if ok else "failed")
        return self.result

    # -- image feature guided motion -------------------------------------------------------------
    def _read_images(self, stage: Stage) -> dict:
        values = self.vision.read(view_images(self.cell, self.capture))
        if values is None:
            raise DemoFailed(f"stage {stage.name!r}: the vision lost the objects")
        return values

    def _target(self, stage: Stage) -> tuple[np.ndarray, float]:
        """Where object 1's end goes: above object 2's end (the needle: above the sleeve's rim,
        on its own side), and the gap."""
        o2 = self.cell.parts[stage.objects[1]]
        top = self._end(o2, "top")
        if stage.objects[0] == "needle":
            m2 = self.cell.manipulators["m2"].cfg.base
            side = np.array([m2[0], m2[1], 0.0]) / math.hypot(m2[0], m2[1])
            rim = (o2.spec.extra["radius"] + o2.spec.extra["outer_radius"]) / 2
            return top + side * rim, 0.15
        return top, self.cfg.target_gap

    def _align(self, stage: Stage, tick) -> bool:
        c, rng = self.cfg, self.rng
        o1 = self.cell.parts[stage.objects[0]]
        mover, tilter = stage.controllers[0], "m3" if "m3" in stage.controllers else None
        o1_name, o2_name = stage.objects
        self.vision.start(self.cell.parts[o1_name], self.cell.parts[o2_name])
        for _ in range(c.max_steps):
            self.log.state(self._read_images(stage))
            target, gap = self._target(stage)
            error = target + np.array([0, 0, gap]) - self._end(o1, "bottom") + rng.normal(0, 0.001, 3)
            tilt = self._tilt(self.cell.parts[o2_name]) if tilter else {}
            if np.abs(error).max() < c.tolerance and all(abs(v) < c.tolerance for v in tilt.values()):
                break
            lateral = math.hypot(*error[:2])
            step = self.gain * error
            if c.approach == "descend_first":  # down to object 2's height first, then in (under a cantilever)
                step[:2] *= float(np.clip(1.0 - abs(error[2]) / 0.6, 0.1, 1.0))
            else:  # over object 2 first, then down (Fig. 3's proper path)
                step[2] *= float(np.clip(1.0 - lateral / 0.6, 0.15, 1.0))
            step *= 1.0 + rng.normal(0, c.step_noise, 3)
            step *= min(1.0, c.max_step / max(np.linalg.norm(step), 1e-12))
            move_by(self.cell.manipulators[mover], **dict(zip("xyz", step)))
            if tilt:
                move_by(self.cell.manipulators[tilter], **{a: -v * self.tilt_gain * (1 + rng.normal(0, c.step_noise))
                                                           for a, v in tilt.items()})
            self._wait(tick, stage.controllers)
        else:
            raise DemoFailed(f"stage {stage.name!r}: not aligned after {c.max_steps} steps")
        self.result.setdefault("aligned_error_um", []).append({k: float(e) * 1e3 for k, e in zip("xyz", error)})
        return True

    # -- force constrained motion --------------------------------------------------------------
    def _force(self, stage: Stage, tick) -> bool:
        c, cell = self.cfg, self.cell
        mover = stage.controllers[0]
        tare = self.tare
        o1, o2 = (cell.parts[n] for n in self.stages[0].objects)
        if stage.name == "compliant insertion":  # down until object 1 sits insert_depth above the plate
            floor = o2.pose()[0][2] - o2.spec.extra["bottom_offset"] + c.insert_depth
            remaining = lambda: self._end(o1, "bottom")[2] - floor  # noqa: E731
            done, largest, smallest, limit = (lambda f: remaining() <= 5e-4), c.insert_step, 0.002, 1.0
        elif stage.name == "needle descent":  # down until the needle touches the module's top
            needle, module = (cell.parts[n] for n in self.stages[5].objects)
            remaining = lambda: self._end(needle, "bottom")[2] - self._end(module, "top")[2]  # noqa: E731
            done, largest, smallest, limit = (lambda f: f[2] >= c.contact_force), 0.02, 0.002, 0.5
        else:  # move out: object 1's gripper 12 mm up (clear of the view and of the needle's gripper), the needle 3 mm
            goal = self._m(mover)[2] * 1e3 + (12.0 if mover == self.stages[0].controllers[0] else 3.0)
            remaining = lambda: goal - self._m(mover)[2] * 1e3  # noqa: E731
            done, largest, smallest, limit = (lambda f: remaining() <= 0.01), 1.0, 0.05, 1.0
        direction = 1.0 if stage.name.endswith("move out") else -1.0
        for _ in range(4 * c.max_steps):
            f = world_force(cell, tare)
            self.log.state({"m": self._m(mover), "f": f})
            if done(f):
                return True
            if np.abs(f).max() > limit:
                self.result["failure"] = f"stage {stage.name!r}: force {np.round(f, 3).tolist()} N over {limit} N"
                return False
            # a person slows down as the end comes near: a third of what is left, within the bounds
            speed = float(np.clip(0.35 * remaining(), smallest, largest))
            if stage.name == "compliant insertion":  # pressing harder: slower, beyond axial_force back off
                speed *= float(np.clip(1.0 - f[2] / c.axial_force, -0.5, 1.0))
            step = np.array([0.0, 0.0, direction * speed])
            lateral = f[:2]
            if np.abs(lateral).max() > c.lateral_force:  # give way sideways (10 mN per µm)
                step[:2] += lateral * 1e-1
            move_by(cell.manipulators[mover], **dict(zip("xyz", step)))
            self._wait(tick, (mover,))
        self.result["failure"] = f"stage {stage.name!r}: not done after {4 * c.max_steps} steps"
        return False

    # -- grip and glue -------------------------------------------------------------------------
    def _grip(self, stage: Stage, tick) -> bool:
        gripper = next(m.gripper for m in self.cell.manipulators.values()
                       if m.gripper is not None and m.gripper.cfg.name == stage.controllers[0])
        self.log.state({"grip": [float(gripper.closed)]})
        gripper.open()
        for _ in range(int(2.0 / self.cell.dt)):
            if gripper.done:
                break
            tick()
        self.log.state({"grip": [float(gripper.closed)]})
        return True

    def _glue(self, stage: Stage, tick) -> bool:
        dispenser = self.cell.dispensers[stage.controllers[0]]
        goal = dispenser.volume + (self.cfg.glue_volume if stage.name == "glue dispensing" else 2.0)
        while True:
            self.log.state({"glue": [dispenser.volume]})
            if dispenser.volume >= goal - 1e-9:
                break
            dispenser.on = True
            for _ in range(int(min(0.25, (goal - dispenser.volume) / dispenser.cfg.rate) / self.cell.dt) or 1):
                tick()
            dispenser.on = False
        self.result["glue_nl"] = dispenser.volume
        return True
