"""What a camera image of the cell depends on that changes while it runs, read from one cell and
set on another built from the same config and seed (a mirror, e.g. in a render process): every
body's base pose and joint positions, and the lights' intensities. Shapes, colours, cameras and
light directions are fixed when the cell is built; welds and clamps are constraints, not drawn."""

from __future__ import annotations

import pybullet as p

from workbench.errors import RecordingError


class PoseState:
    """Reads the state of ``cell``; its movable joints are listed once, when it is made."""

    def __init__(self, cell):
        self.cell = cell
        c = cell.client
        self.bodies = [p.getBodyUniqueId(i, physicsClientId=c) for i in range(p.getNumBodies(physicsClientId=c))]
        self.joints = {b: [j for j in range(p.getNumJoints(b, physicsClientId=c))
                           if p.getJointInfo(b, j, physicsClientId=c)[3] >= 0]  # has a position (not fixed)
                       for b in self.bodies}

    def read(self) -> tuple:
        """(bodies, lights): bodies = [(body id, position, orientation xyzw, joint positions)] in the
        order the cell made them, lights = {name: intensity}."""
        c = self.cell.client
        if p.getNumBodies(physicsClientId=c) != len(self.bodies):
            raise RecordingError(f"the cell has {p.getNumBodies(physicsClientId=c)} bodies, it was built with "
                                 f"{len(self.bodies)}: a body made while it runs has no copy in the render "
                                 "process; record with record.render=inline")
        bodies = []
        for b in self.bodies:
            pos, orn = p.getBasePositionAndOrientation(b, physicsClientId=c)
            joints = self.joints[b]
            q = tuple(s[0] for s in p.getJointStates(b, joints, physicsClientId=c)) if joints else ()
            bodies.append((b, pos, orn, q))
        return bodies, {name: light.intensity for name, light in self.cell.lights.items()}

    def apply(self, state: tuple) -> None:
        """Put this cell (a mirror of the one ``state`` was read from) in ``state``."""
        bodies, lights = state
        c = self.cell.client
        if [b[0] for b in bodies] != self.bodies:
            raise RecordingError(f"the state names bodies {[b[0] for b in bodies]}, this cell has {self.bodies}: "
                                 "it is not a mirror of the cell it was read from")
        for b, pos, orn, q in bodies:
            p.resetBasePositionAndOrientation(b, pos, orn, physicsClientId=c)
            for j, value in zip(self.joints[b], q):
                p.resetJointState(b, j, value, physicsClientId=c)
        for name, intensity in lights.items():
            self.cell.lights[name].set(intensity)
