"""A manipulator: a serial chain of servoed axes, optionally ending in an F/T sensor and a gripper.

Built as one PyBullet multibody from a ``ManipulatorConfig``. The chain's carriages have no
collision shapes (they stand for guide rails); the palm and fingers collide.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from workbench.cell.geometry import IDENTITY, BodySpec, Shape, compound, mass_properties
from workbench.cell.gripper import Gripper
from workbench.cell.sensors import ForceTorqueSensor
from workbench.cell.servo import AxisServo
from workbench.cell.wrist import CompliantWrist
from workbench.errors import ConfigError

AXIS_TYPES = {"prismatic": p.JOINT_PRISMATIC, "revolute": p.JOINT_REVOLUTE}


@dataclass
class Link:
    frame: str  # /tf child frame name
    index: int  # PyBullet link index
    shapes: tuple[Shape, ...]


@dataclass(frozen=True)
class Tool:
    """A part built into the chain as a fixed link (a rigid hold): its body spec, the link frame it
    hangs from (e.g. ``m1/palm``) and its pose in that frame (mm, xyzw)."""

    spec: BodySpec
    parent: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    inertia_scale: float = 1.0


class Manipulator:
    def __init__(self, client: int, name: str, cfg, dt: float, tools: tuple[Tool, ...] = ()):
        self.client, self.name, self.cfg, self.dt = client, name, cfg, dt
        if not cfg.axes:
            raise ConfigError(f"cell.manipulators.{name}.axes", "expected at least one axis")
        self.links: list[Link] = []
        masses, cols, vis, pos, parents, types, axes = [], [], [], [], [], [], []

        orns = []

        def add(frame, shapes, mass, position, parent, jtype, axis, collide, orientation=IDENTITY):
            self.links.append(Link(frame, len(self.links), tuple(shapes)))
            masses.append(mass)
            cols.append(compound(client, tuple(shapes), "collision") if collide else -1)
            vis.append(compound(client, tuple(shapes), "visual"))
            pos.append(position)
            orns.append(orientation)
            parents.append(parent)
            types.append(jtype)
            axes.append(axis)
            return len(self.links)  # parent index of the next link (0 = base)

        parent = 0
        for axis_name, a in cfg.axes.items():
            key = f"cell.manipulators.{name}.axes.{axis_name}"
            if a.type not in AXIS_TYPES:
                raise ConfigError(f"{key}.type", f"got {a.type!r}, expected prismatic or revolute")
            if a.limits[0] > a.limits[1]:
                raise ConfigError(f"{key}.limits", f"got {list(a.limits)}, expected [lower, upper]")
            box = Shape("box", tuple(s / 2 for s in a.size), color=tuple(a.color))
            parent = add(f"{name}/{axis_name}", [box], a.mass, tuple(a.offset), parent,
                         AXIS_TYPES[a.type], tuple(a.axis), collide=False)
        self.axis_names = list(cfg.axes)
        self.wrist_links: list[int] = []
        if cfg.wrist is not None:  # two joints at the last axis's bottom face: the palm's top
            last = cfg.axes[self.axis_names[-1]]
            for k, (joint, axis) in enumerate(CompliantWrist.AXES):
                pivot = Shape("box", (0.3, 0.3, 0.3), color=(0.4, 0.4, 0.45, 1.0))
                parent = add(f"{name}/{joint}", [pivot], 0.001, (0.0, 0.0, -last.size[2] / 2 if k == 0 else 0.0),
                             parent, p.JOINT_REVOLUTE, axis, collide=False)
                self.wrist_links.append(parent - 1)
        self.sensor_link = self.palm_link = None
        self.finger_links: list[int] = []
        g = cfg.gripper
        if g is not None or cfg.ft_sensor is not None:
            palm = g.palm_size if g is not None else cfg.ft_sensor.flange_size
            palm_mass = g.mass if g is not None else 0.1
            last = cfg.axes[self.axis_names[-1]]
            offset = tuple(g.palm_offset) if g is not None else (0.0, 0.0, 0.0)
            color = tuple(g.color) if g is not None else (0.25, 0.25, 0.28, 1.0)
            shape = Shape("box", tuple(s / 2 for s in palm), position=offset, color=color)
            # The sensor joint is fixed; its parent is the last axis link (or the wrist), never link
            # 0 (a fixed joint under link 0 gets no contact response in PyBullet).
            drop = palm[2] / 2 + (0.0 if self.wrist_links else last.size[2] / 2)
            parent = add(f"{name}/palm", [shape], palm_mass, (0.0, 0.0, -drop), parent, p.JOINT_FIXED,
                         (0, 0, 1), collide=True)
            self.palm_link = parent - 1
        if g is not None:
            fx, fy, fz = g.finger_size
            for side, sign in (("finger_left", 1.0), ("finger_right", -1.0)):
                shape = Shape("box", (fx / 2, fy / 2, fz / 2), color=tuple(v * 0.6 for v in g.color[:3]) + (1.0,))
                add(f"{name}/{side}", [shape], g.mass, (0.0, sign * fy / 2, -(g.palm_size[2] + fz) / 2),
                    self.palm_link + 1, p.JOINT_PRISMATIC, (0.0, sign, 0.0), collide=True)
                self.finger_links.append(len(self.links) - 1)
        self.tool_links: dict[str, int] = {}
        for tool in tools:
            parent_link = next((link.index for link in self.links if link.frame == tool.parent), None)
            if parent_link is None:
                raise ConfigError(f"cell.parts.{tool.spec.name}.hold", f"rigid on {tool.parent!r}, expected a link "
                                  f"of {name}: " + ", ".join(link.frame for link in self.links))
            add(tool.spec.name, tool.spec.shapes, tool.spec.mass, tool.position, parent_link + 1, p.JOINT_FIXED,
                (0, 0, 1), collide=True, orientation=tool.orientation)
            self.tool_links[tool.spec.name] = len(self.links) - 1
        n = len(self.links)
        self.body = p.createMultiBody(
            baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=-1,
            basePosition=tuple(cfg.base), baseOrientation=p.getQuaternionFromEuler(np.radians(cfg.base_rpy)),
            linkMasses=masses, linkCollisionShapeIndices=cols,
            linkVisualShapeIndices=vis, linkPositions=pos, linkOrientations=orns,
            linkInertialFramePositions=[(0, 0, 0)] * n, linkInertialFrameOrientations=[IDENTITY] * n,
            linkParentIndices=parents, linkJointTypes=types, linkJointAxis=axes,
            physicsClientId=client)
        self.dof = [i for i, t in enumerate(types) if t != p.JOINT_FIXED]
        for i in range(n):
            p.changeDynamics(self.body, i, maxJointVelocity=1e5, lateralFriction=1.0,
                             restitution=0.0, linearDamping=0.0, angularDamping=0.0,
                             physicsClientId=client)
        for tool in tools:  # the part's own friction, its mass over its volume (see geometry.create_body)
            link = self.tool_links[tool.spec.name]
            volume, _, inertia = mass_properties(tool.spec.shapes)
            p.changeDynamics(self.body, link, lateralFriction=tool.spec.friction, physicsClientId=client,
                             localInertiaDiagonal=(tool.spec.mass / volume * tool.inertia_scale * np.diag(inertia)).tolist())
            if len(tool.spec.shapes) > 1:  # a shape array has no colours of its own
                p.changeVisualShape(self.body, link, rgbaColor=tool.spec.shapes[0].color, physicsClientId=client)
        p.setJointMotorControlArray(self.body, self.dof, p.VELOCITY_CONTROL,
                                    forces=[0.0] * len(self.dof), physicsClientId=client)
        home = [a.home * (np.pi / 180 if a.type == "revolute" else 1.0) for a in cfg.axes.values()]
        home += [0.0] * len(self.wrist_links)
        home += [g.stroke] * len(self.finger_links) if g is not None else []
        for j, q in zip(self.dof, home):
            p.resetJointState(self.body, j, q, physicsClientId=client)
        mass_matrix = np.array(p.calculateMassMatrix(self.body, home, physicsClientId=client))
        self.servos = [AxisServo(k, a, mass_matrix[i, i]) for i, (k, a) in enumerate(cfg.axes.items())]
        self.finger_start = len(self.servos) + len(self.wrist_links)  # dof order: axes, wrist, fingers
        self.wrist = None
        if cfg.wrist is not None:
            self.wrist = CompliantWrist(f"cell.manipulators.{name}.wrist", cfg.wrist,
                                        [mass_matrix[i, i] for i in range(len(self.servos), self.finger_start)], dt)
        self.gripper = None
        if g is not None:
            self.gripper = Gripper(self, g, [mass_matrix[i, i] for i in range(self.finger_start, len(self.dof))])
        self.sensor = None
        if cfg.ft_sensor is not None:
            self.sensor = ForceTorqueSensor(client, self.body, self.palm_link, cfg.ft_sensor, dt,
                                            frame=self.links[self.palm_link].frame)
        self._zeros = [0.0] * len(self.dof)
        # calculateInverseDynamics takes gravity in the base frame as if the base were unrotated:
        # for a turned base (a stage standing up) it runs with gravity expressed in that frame
        self._gravity = self._base_gravity = None
        if any(cfg.base_rpy):
            e = p.getPhysicsEngineParameters(physicsClientId=client)
            self._gravity = np.array([e["gravityAccelerationX"], e["gravityAccelerationY"], e["gravityAccelerationZ"]])
            rot = np.array(p.getMatrixFromQuaternion(p.getQuaternionFromEuler(np.radians(cfg.base_rpy)))).reshape(3, 3)
            self._base_gravity = rot.T @ self._gravity
        self._last_forces = list(self._zeros)  # joint forces applied in the last step

    # -- commanding ------------------------------------------------------------------------
    def servo(self, axis: str) -> AxisServo:
        return self.servos[self.axis_names.index(axis)]

    def move(self, speed_scale: float = 1.0, **targets: float) -> None:
        """Command axes by name in config units (mm or deg)."""
        for axis, value in targets.items():
            s = self.servo(axis)
            s.move_to(value * s.scale, speed=s.vmax * speed_scale)

    def settled(self, tolerance: float = 0.01) -> bool:
        """Every axis done and within ``tolerance`` (mm or deg) of its target, at rest."""
        q, qd = self.joint_positions()
        return all(s.done and abs(q[i] - s.target) <= tolerance * s.scale and abs(qd[i]) <= 10 * tolerance * s.scale
                   for i, s in enumerate(self.servos))

    @property
    def idle(self) -> bool:
        return all(s.done for s in self.servos) and (self.gripper is None or self.gripper.done)

    # -- simulation ------------------------------------------------------------------------
    def joint_positions(self) -> tuple[list[float], list[float]]:
        states = p.getJointStates(self.body, self.dof, physicsClientId=self.client)
        return [s[0] for s in states], [s[1] for s in states]

    def apply_controls(self) -> None:
        q, qd = self.joint_positions()
        if self._base_gravity is not None:
            p.setGravity(*self._base_gravity, physicsClientId=self.client)
        ff = p.calculateInverseDynamics(self.body, q, self._zeros, self._zeros,
                                        physicsClientId=self.client)
        if self._base_gravity is not None:
            p.setGravity(*self._gravity, physicsClientId=self.client)
        forces = [s.update(self.dt, q[i], qd[i], ff[i]) for i, s in enumerate(self.servos)]
        n = self.finger_start
        if self.wrist is not None:  # passive: no gravity feed-forward (the spring carries the tool)
            forces += self.wrist.torques(q[len(self.servos):n], qd[len(self.servos):n])
        if self.gripper is not None:
            forces += self.gripper.update(q[n:], qd[n:], ff[n:])
        p.setJointMotorControlArray(self.body, self.dof, p.TORQUE_CONTROL, forces=forces,
                                    physicsClientId=self.client)
        self._last_forces = forces

    def after_step(self) -> None:
        if self.sensor is not None:
            self.sensor.update()
        if self.gripper is not None:
            self.gripper.after_step()

    # -- state -----------------------------------------------------------------------------
    def joint_states(self) -> list[tuple[str, float, float, float]]:
        """(name, position, velocity, effort) per axis in SI (m or rad, m/s or rad/s, N or N·m)."""
        q, qd = self.joint_positions()
        forces = self._last_forces
        names = [f"{self.name}/{a}" for a in self.axis_names]
        names += [f"{self.name}/{joint}" for joint, _ in CompliantWrist.AXES][: len(self.wrist_links)]
        names += [f"{self.name}/{f}" for f in ("finger_left", "finger_right")][: len(self.finger_links)]
        out = []
        for i, name in enumerate(names):
            revolute = self.servos[i].revolute if i < len(self.servos) else i < self.finger_start
            pos = self.servos[i].encoder(q[i]) if i < len(self.servos) else q[i]
            lin, eff = (1.0, 1e-6) if revolute else (1e-3, 1e-3)
            out.append((name, pos * lin, qd[i] * lin, forces[i] * eff))
        return out

    def commands(self) -> tuple[list[dict], dict | None]:
        """What is commanded now, in SI (m or rad, m/s or rad/s): per axis the setpoint (``target``),
        the speed it moves at (``speed``) and the servo's reference on its way there (``reference``,
        ``reference_velocity``); the gripper's command ``closed`` (None without a gripper)."""
        axes = []
        for a, s in zip(self.axis_names, self.servos):
            si = 1.0 if s.revolute else 1e-3
            axes.append({"name": f"{self.name}/{a}", "target": s.target * si, "speed": s.speed * si,
                         "reference": s.ref * si, "reference_velocity": s.ref_vel * si})
        gripper = None if self.gripper is None else {"name": self.gripper.cfg.name, "manipulator": self.name,
                                                     "closed": self.gripper.closed}
        return axes, gripper

    def link_poses(self) -> list[tuple[str, tuple, tuple]]:
        states = p.getLinkStates(self.body, list(range(len(self.links))), computeForwardKinematics=1,
                                 physicsClientId=self.client)
        return [(link.frame, s[4], s[5]) for link, s in zip(self.links, states) if link.frame not in self.tool_links]

    def tcp(self) -> np.ndarray:
        """World position (mm) of the tool centre point: between the fingers, or the palm."""
        if self.finger_links:
            states = p.getLinkStates(self.body, self.finger_links, computeForwardKinematics=1,
                                     physicsClientId=self.client)
            return np.mean([s[4] for s in states], axis=0)
        link = self.palm_link if self.palm_link is not None else len(self.links) - 1
        return np.array(p.getLinkState(self.body, link, computeForwardKinematics=1,
                                       physicsClientId=self.client)[4])

    def cartesian(self, position) -> dict[str, float]:
        """Axis targets (mm) that put the TCP at a world position, for chains whose prismatic axes
        span x, y, z (gantries): a least-squares solve along the axes' world directions."""
        q, _ = self.joint_positions()
        prismatic = [i for i, s in enumerate(self.servos) if not s.revolute]
        states = p.getLinkStates(self.body, [self.dof[i] for i in prismatic], computeForwardKinematics=1,
                                 physicsClientId=self.client)
        info = [p.getJointInfo(self.body, self.dof[i], physicsClientId=self.client) for i in prismatic]
        dirs = []
        for s, inf in zip(states, info):
            rot = np.array(p.getMatrixFromQuaternion(s[5])).reshape(3, 3)
            dirs.append(rot @ np.array(inf[13]))
        jac = np.array(dirs).T
        delta, *_ = np.linalg.lstsq(jac, np.asarray(position, float) - self.tcp(), rcond=None)
        if np.linalg.norm(jac @ delta - (np.asarray(position, float) - self.tcp())) > 1e-6:
            raise ValueError(f"manipulator {self.name} cannot reach {list(position)} with its prismatic axes")
        return {self.axis_names[i]: q[i] + d for i, d in zip(prismatic, delta)}
