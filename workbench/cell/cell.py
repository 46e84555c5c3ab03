"""The assembly cell: one PyBullet DIRECT world with manipulators, parts, cameras and lights."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
from omegaconf import OmegaConf
from scipy.spatial.transform import Rotation

from workbench.cell.camera import Camera, Light, load_egl
from workbench.cell.fixture import Fixture
from workbench.cell.geometry import BodySpec, Shape, create_body
from workbench.cell.kinematics import Kinematics
from workbench.cell.manipulator import Manipulator, Tool
from workbench.cell.parts import build_part
from workbench.cell.rest import Resting
from workbench.errors import ConfigError


class Dispenser:
    """A glue dispenser (IO): while on, glue leaves its tool (a needle) at ``rate`` nl/s; ``volume``
    is what has been dispensed so far (nl). The glue itself is not simulated."""

    def __init__(self, name: str, cfg, parts: dict):
        if cfg.tool not in parts:
            raise ConfigError(f"cell.dispensers.{name}.tool", f"got {cfg.tool!r}, expected a part: " + ", ".join(parts))
        if cfg.rate <= 0:
            raise ConfigError(f"cell.dispensers.{name}.rate", f"got {cfg.rate}, expected > 0 nl/s")
        self.name, self.cfg, self.on, self.volume = name, cfg, False, 0.0

    def step(self, dt: float) -> None:
        if self.on:
            self.volume += self.cfg.rate * dt


class Part:
    """A body of the parts catalog, resting on its support: the table, another part (a tray) or a
    manipulator link (a stage's plate); ``support()`` gives the centre of that top face (mm)."""

    link = -1  # its body's base: a loose part is a body of its own

    def __init__(self, client: int, spec: BodySpec, cfg, support):
        self.client, self.spec, self.cfg, self.name = client, spec, cfg, spec.name
        self.support = support
        self.body = create_body(client, spec, (0, 0, 0))
        if not cfg.inertia_scale > 0:
            raise ConfigError(f"cell.parts.{spec.name}.inertia_scale", f"got {cfg.inertia_scale}, expected > 0")
        if cfg.inertia_scale != 1.0:
            inertia = p.getDynamicsInfo(self.body, -1, physicsClientId=client)[2]
            p.changeDynamics(self.body, -1, localInertiaDiagonal=[v * cfg.inertia_scale for v in inertia],
                             physicsClientId=client)
        self.place(cfg.position, cfg.yaw)

    def place(self, xy, yaw_deg: float) -> None:
        """Put the part at rest on its support at (x, y) mm from the support's centre (the table's
        centre is the world origin), rotated yaw_deg about z."""
        x0, y0, top = self.support()
        z = top + self.spec.extra["bottom_offset"]
        orn = p.getQuaternionFromEuler((0, 0, math.radians(yaw_deg)))
        p.resetBasePositionAndOrientation(self.body, (x0 + xy[0], y0 + xy[1], z), orn, physicsClientId=self.client)
        p.resetBaseVelocity(self.body, (0, 0, 0), (0, 0, 0), physicsClientId=self.client)

    def pose(self) -> tuple[tuple, tuple]:
        return p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)

    def yaw(self) -> float:
        return math.degrees(p.getEulerFromQuaternion(self.pose()[1])[2])

    @property
    def top(self) -> float:
        """Height (mm) of the part's top face, from its current pose."""
        return self.pose()[0][2] - self.spec.extra["bottom_offset"] + self.spec.extra["height"]


class RigidPart(Part):
    """A part held rigidly (``hold: rigid``): a fixed link of its manipulator's chain, moving with it."""

    def __init__(self, client: int, spec: BodySpec, cfg, manipulator: Manipulator):
        self.client, self.spec, self.cfg, self.name = client, spec, cfg, spec.name
        self.body, self.link = manipulator.body, manipulator.tool_links[spec.name]

    def place(self, xy, yaw_deg: float) -> None:
        raise ValueError(f"part {self.name} is held rigidly (hold: rigid): it moves with its manipulator only")

    def pose(self) -> tuple[tuple, tuple]:
        return tuple(p.getLinkState(self.body, self.link, computeForwardKinematics=1, physicsClientId=self.client)[4:6])


def rigid_tools(cell, specs: dict) -> dict[str, list[Tool]]:
    """Per manipulator, the parts it holds rigidly (``hold: rigid``) as fixed links of its chain: one
    held_by its gripper hangs from its palm as a gripped part is placed (top 0.05 mm under the palm),
    one on its palm (support) rests on the palm's top face; both at their ``position`` and ``yaw``,
    with the manipulator at home."""
    tools: dict[str, list[Tool]] = {name: [] for name in cell.manipulators}
    for name, (spec, cfg) in specs.items():
        key = f"cell.parts.{name}.hold"
        if cfg.hold == "grip":
            continue
        if cfg.hold != "rigid":
            raise ConfigError(key, f"got {cfg.hold!r}, expected grip or rigid")
        owner = cfg.held_by or cfg.support.split("/")[0]
        m = cell.manipulators.get(owner)
        if m is None or (not cfg.held_by and cfg.support != f"{owner}/palm") or (cfg.held_by and m.gripper is None):
            raise ConfigError(key, "rigid, expected the part held_by a manipulator with a gripper or on a "
                              "manipulator's palm (support: <manipulator>/palm)")
        rot = Kinematics(m).forward([a.home for a in m.axes.values()])[1]  # the palm's, at home
        plate = m.gripper.palm_size if m.gripper is not None else m.ft_sensor.flange_size
        if cfg.held_by:
            z = -(plate[2] / 2 + 0.05 + spec.extra["height"])
        else:
            z = float(np.abs(rot[2]) @ np.asarray(plate)) / 2
        offset = rot.T @ np.array([cfg.position[0], cfg.position[1], z + spec.extra["bottom_offset"]])
        turn = Rotation.from_matrix(rot.T) * Rotation.from_euler("z", cfg.yaw, degrees=True)  # yaw in the world
        tools[owner].append(Tool(spec, f"{owner}/palm", tuple(offset.tolist()), tuple(turn.as_quat().tolist()),
                                 cfg.inertia_scale))
    return tools


def check_physics(physics) -> None:
    """ConfigError unless the physics settings can run."""
    if not 0 < physics.dt <= 0.01:
        raise ConfigError("physics.dt", f"got {physics.dt}, expected 0 < dt <= 0.01 s")


class Cell:
    """Build from the ``physics`` and ``cell`` config nodes; ``seed`` drives every random choice."""

    def __init__(self, physics, cell, seed: int = 0):
        # plain dataclasses from here on: DictConfig attribute access is too slow for the step loop
        physics, cell = (OmegaConf.to_object(c) if OmegaConf.is_config(c) else c for c in (physics, cell))
        self.physics, self.cfg = physics, cell
        check_physics(physics)
        self.client = p.connect(p.DIRECT)
        try:
            self._build(physics, cell, seed)
        except BaseException:  # a bad module config must not leak a PyBullet client
            self.close()
            raise
        self.reset_clock()

    def _build(self, physics, cell, seed: int) -> None:
        c = self.client
        p.setPhysicsEngineParameter(fixedTimeStep=physics.dt, numSolverIterations=physics.solver_iterations,
                                    erp=physics.erp, contactERP=physics.erp, frictionERP=physics.erp,
                                    enableConeFriction=1, deterministicOverlappingPairs=1,
                                    physicsClientId=c)
        p.setGravity(0, 0, -physics.gravity, physicsClientId=c)
        egl = any(cam.renderer == "egl" for cam in cell.cameras.values()) and load_egl(c)
        self.dt = physics.dt
        self.step_count = 0
        tx, ty, tz = cell.table_size
        table = BodySpec("table", (Shape("box", (tx / 2, ty / 2, tz / 2), color=(0.85, 0.85, 0.8, 1.0)),),
                         friction=0.5)
        self.table = create_body(c, table, (0, 0, -tz / 2))
        self.table_spec = table
        self.table_top = 0.0
        specs = {name: build_part(name, node) for name, node in cell.parts.items() if node is not None}
        tools = rigid_tools(cell, specs)
        self.manipulators = {name: Manipulator(c, name, m, physics.dt, tuple(tools[name]))
                             for name, m in cell.manipulators.items()}
        self.parts: dict[str, Part] = {}
        for name, (spec, part_cfg) in specs.items():
            owner = next((m for m in self.manipulators.values() if name in m.tool_links), None)
            if owner is not None:  # hold: rigid (rigid_tools)
                self.parts[name] = RigidPart(c, spec, part_cfg, owner)
                continue
            support = self._holder(name, part_cfg.held_by) if part_cfg.held_by else \
                self._support(name, part_cfg.support)
            self.parts[name] = Part(c, spec, part_cfg, support)
        self.switches = {name: False for name in cell.switches}
        loose = {n: part for n, part in self.parts.items() if not isinstance(part, RigidPart)}
        for m in self.manipulators.values():
            if m.gripper is not None:
                m.gripper.parts = {n: part.body for n, part in loose.items() if part.spec.mass > 0}
        for name, part in self.parts.items():
            if part.cfg.held_by:
                self.manipulators[part.cfg.held_by].gripper.hold(name, part.spec.extra["outer_radius"],
                                                                 rigid=name not in loose)
        self.dispensers = {name: Dispenser(name, d, self.parts) for name, d in cell.dispensers.items() if d is not None}
        self.fixtures = {name: self._fixture(name, f) for name, f in cell.fixtures.items()}
        if any(f.clamped for f in cell.fixtures.values()):
            p.performCollisionDetection(physicsClientId=c)  # contacts of the parts as placed
            for name, f in cell.fixtures.items():
                if f.clamped and not self.fixtures[name].clamp():
                    raise ConfigError(f"cell.fixtures.{name}.clamped", "nothing to clamp: expected one of its "
                                      f"parts {list(f.parts)} to rest on {f.link}")
        self.lights = {name: Light(name, l) for name, l in cell.lights.items()}
        for name, cam in cell.cameras.items():
            unknown = [l for l in cam.lights if l not in self.lights]
            if unknown:
                raise ConfigError(f"cell.cameras.{name}.lights", f"got {unknown}, expected lights of cell.lights: "
                                  + ", ".join(self.lights))
        self.cameras = {name: Camera(c, name, cam, np.random.default_rng([seed, i]), self._mount(name, cam.mount),
                                     egl) for i, (name, cam) in enumerate(cell.cameras.items())}
        for body in [self.table] + [part.body for part in loose.values()]:
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c)
        self.resting = self._resting(physics.rest, loose)

    def _resting(self, rest, loose: dict) -> Resting | None:
        if rest.after < 0 or rest.speed <= 0 or rest.margin < 0:
            raise ConfigError("physics.rest", f"got after={rest.after}, speed={rest.speed}, margin={rest.margin}: "
                              "expected after >= 0 s (0 = never), speed > 0 mm/s, margin >= 0 mm")
        if rest.after == 0:
            return None
        resting = Resting(self.client, {n: part.body for n, part in loose.items() if part.spec.mass > 0},
                          rest.after, rest.speed, rest.margin, self.dt)
        for fixture in self.fixtures.values():
            fixture.before_clamp = resting.wake_all
        return resting

    def _held(self) -> set[str]:
        held = {m.gripper.grasped for m in self.manipulators.values() if m.gripper is not None and m.gripper.grasped}
        for f in self.fixtures.values():
            held.update(f.clamped)
        return held

    def reset_clock(self, settle_steps: int = 10) -> None:
        """Run a few steps so contacts and sensors hold real values, then start the clock at 0.
        Call after moving parts (a teacher placing its part) so t = 0 is a state at rest."""
        for _ in range(settle_steps):
            self.step()
        self.step_count = 0

    def _link(self, frame: str) -> tuple[int, int] | None:
        """(body, link index) of a manipulator link frame such as ``gantry/palm``; None if none."""
        for m in self.manipulators.values():
            for link in m.links:
                if link.frame == frame:
                    return m.body, link.index
        return None

    def _links_expected(self) -> str:
        return "a manipulator link: " + ", ".join(link.frame for m in self.manipulators.values() for link in m.links)

    def _fixture(self, name: str, cfg) -> Fixture:
        key = f"cell.fixtures.{name}"
        where = (self.table, -1) if cfg.link == "table" else self._link(cfg.link)
        if where is None:
            raise ConfigError(f"{key}.link", f"got {cfg.link!r}, expected table or {self._links_expected()}")
        unknown = [n for n in cfg.parts if n not in self.parts]
        if unknown:
            raise ConfigError(f"{key}.parts", f"got {unknown}, expected parts of cell.parts: {', '.join(self.parts)}")
        rigid = [n for n in cfg.parts if isinstance(self.parts[n], RigidPart)]
        if rigid:
            raise ConfigError(f"{key}.parts", f"got {rigid}, held rigidly (hold: rigid): a fixture clamps loose parts only")
        return Fixture(name, *where, {n: self.parts[n].body for n in cfg.parts}, self.client)

    def _support(self, part: str, on: str):
        """The function giving the centre (mm) of the top face a part rests on."""
        if not on:
            return lambda: (0.0, 0.0, self.table_top)
        if on in self.parts:
            other = self.parts[on]
            return lambda: (*other.pose()[0][:2], other.top)
        where = self._link(on)
        if where is None:
            raise ConfigError(f"cell.parts.{part}.support", f"got {on!r}, expected '' (the table), a part listed "
                              f"before it ({', '.join(self.parts) or 'none'}) or {self._links_expected()}")
        body, index = where
        half = next(link.shapes[0].size for m in self.manipulators.values() for link in m.links
                    if (m.body, link.index) == where)

        def top():
            pos, orn = p.getLinkState(body, index, computeForwardKinematics=1, physicsClientId=self.client)[4:6]
            rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
            return pos[0], pos[1], pos[2] + float(np.abs(rot[2]) @ np.asarray(half))
        return top

    def _holder(self, part: str, manipulator: str):
        """For a part held at the start: the point its top goes to, under the gripper's palm."""
        m = self.manipulators.get(manipulator)
        if m is None or m.gripper is None:
            raise ConfigError(f"cell.parts.{part}.held_by", f"got {manipulator!r}, expected a manipulator with a "
                              "gripper: " + ", ".join(n for n, m in self.manipulators.items() if m.gripper))
        height = build_part(part, self.cfg.parts[part])[0].extra["height"]
        g = m.gripper.cfg

        def top():  # the part's top 0.05 mm under the palm, its bottom below the fingers' middle
            pos = p.getLinkState(m.body, m.palm_link, computeForwardKinematics=1, physicsClientId=self.client)[4]
            return pos[0], pos[1], pos[2] - g.palm_size[2] / 2 - 0.05 - height
        return top

    def _mount(self, camera: str, frame: str):
        """The world-pose function of the manipulator link a camera is mounted on (None: fixed)."""
        if not frame:
            return None
        where = self._link(frame)
        if where is None:
            raise ConfigError(f"cell.cameras.{camera}.mount", f"got {frame!r}, expected {self._links_expected()}")
        body, index = where
        return lambda: tuple(tuple(v) for v in p.getLinkState(body, index, computeForwardKinematics=1,
                                                              physicsClientId=self.client)[4:6])

    @property
    def time(self) -> float:
        return self.step_count * self.dt

    def step(self) -> None:
        for m in self.manipulators.values():
            m.apply_controls()
        p.stepSimulation(physicsClientId=self.client)
        for m in self.manipulators.values():
            m.after_step()
        if self.resting is not None:
            self.resting.step(self._held())
        for d in self.dispensers.values():
            d.step(self.dt)
        self.step_count += 1

    def settle(self, seconds: float) -> None:
        for _ in range(int(round(seconds / self.dt))):
            self.step()

    # -- state snapshots for the recorder ------------------------------------------------------
    def frames(self) -> list[tuple[str, tuple, tuple]]:
        """(frame, position mm, quaternion xyzw) of every body and link, in the world: the table,
        every part, manipulator link and camera (every frame ``scene()`` draws in)."""
        table = p.getBasePositionAndOrientation(self.table, physicsClientId=self.client)
        out = [("table", *table)] + [(name, *part.pose()) for name, part in self.parts.items()]
        for m in self.manipulators.values():
            out += m.link_poses()
        for name, cam in self.cameras.items():
            pos, rot = cam.pose()
            out.append((f"camera/{name}", tuple(pos), tuple(rot)))
        return out

    def joint_states(self) -> list[tuple[str, float, float, float]]:
        return [js for m in self.manipulators.values() for js in m.joint_states()]

    def commands(self) -> dict:
        """The /command payload: every axis's and gripper's commanded setpoints (``Manipulator.commands``)."""
        out: dict = {"axes": [], "grippers": []}
        for m in self.manipulators.values():
            axes, gripper = m.commands()
            out["axes"] += axes
            out["grippers"] += [gripper] if gripper is not None else []
        return out

    def io(self) -> dict:
        state: dict = {}
        for m in self.manipulators.values():
            if m.gripper is not None:
                state[m.gripper.cfg.name] = {"closed": m.gripper.closed, "width": m.gripper.width() * 1e-3,
                                             "holding": m.gripper.grasped or ""}
        for name, f in self.fixtures.items():
            state[name] = {"closed": f.closed, "holding": ",".join(sorted(f.clamped))}
        for name, on in self.switches.items():
            state[name] = {"on": on}
        for name, d in self.dispensers.items():
            state[name] = {"on": d.on, "volume_nl": d.volume}
        state["lights"] = {name: light.intensity for name, light in self.lights.items()}
        return state

    def contact_force(self, a: str, b: str) -> float:
        """The summed normal force (mN) of the contacts between parts ``a`` and ``b`` (last step); of
        a part asleep on the other (``physics.rest``), the force its weld carries."""
        pa, pb = self.parts[a], self.parts[b]
        if self.resting is not None:
            for part, on in ((a, pb), (b, pa)):
                if (on.body, on.link) in self.resting.supports(part):
                    return self.resting.load(part)
        points = p.getContactPoints(pa.body, pb.body, linkIndexA=pa.link, linkIndexB=pb.link, physicsClientId=self.client)
        return float(sum(c[9] for c in points))

    def sensors(self):
        return [m.sensor for m in self.manipulators.values() if m.sensor is not None]

    def scene(self) -> list[tuple[str, tuple[Shape, ...]]]:
        """(frame, shapes in that frame) of everything drawn: table, parts, manipulator links."""
        out = [("table", self.table_spec.shapes)]
        out += [(name, part.spec.shapes) for name, part in self.parts.items()]
        for m in self.manipulators.values():
            out += [(link.frame, link.shapes) for link in m.links if link.frame not in m.tool_links]
        return out

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

