"""Parts at rest: a loose part that has lain still on what it rests on for ``physics.rest.after``
seconds is welded to it, with their contacts left out, as a fixture clamps a part; anything else
coming within ``margin`` of it (a finger, a needle, another part), a grasp or a clamp wakes it:
the weld goes and its contacts are back.

Why: a part seated in a bore keeps ~80-100 contact points in the solver for as long as it lies
there, 2-5x the cost of a physics step with nothing in contact (a released sleeve in its cavity
while the needle works, seed 001). At rest those contacts carry its weight and nothing else; the
weld carries the same load to the same link (the F/T sensor under it reads the same), and the part
keeps its pose to the solver's tolerance. Bullet's own sleeping is off in every cell (the part's
island holds servoed multibody links, which would keep it awake).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pybullet as p

from workbench.cell.weld import weld


PRESSES = 0.1  # a body presses on the part from above when its contact force points down by this share


@dataclass
class Asleep:
    constraint: int
    supports: list[tuple[int, int]]  # (body, link) it touched, its carrier first: their contacts are left out


@dataclass
class Resting:
    """The parts at rest in one cell; ``step()`` after every physics step."""

    client: int
    bodies: dict[str, int]  # the loose parts: name -> body
    after: float  # s still before sleeping (0: never)
    speed: float  # mm/s (and deg/s): still
    margin: float  # mm: another body this close wakes a sleeping part
    dt: float
    still: dict[str, float] = field(default_factory=dict)
    asleep: dict[str, Asleep] = field(default_factory=dict)

    def step(self, held: set[str]) -> None:
        for name, body in self.bodies.items():
            if name in held:
                self.wake(name)
                self.still[name] = 0.0
            elif name in self.asleep:
                if self._approached(name, body):
                    self.wake(name)
            elif not self._moving(body, -1):
                self.still[name] = self.still.get(name, 0.0) + self.dt
                if self.still[name] >= self.after - 1e-9:
                    self._sleep(name, body)
            else:
                self.still[name] = 0.0

    def wake(self, name: str) -> None:
        sleeping = self.asleep.pop(name, None)
        if sleeping is None:
            return
        p.removeConstraint(sleeping.constraint, physicsClientId=self.client)
        for body, link in sleeping.supports:
            p.setCollisionFilterPair(body, self.bodies[name], link, -1, 1, physicsClientId=self.client)
        self.still[name] = 0.0

    def wake_all(self) -> None:
        """Wake every part, their contacts computed again (before a fixture looks for what touches it)."""
        if self.asleep:
            for name in list(self.asleep):
                self.wake(name)
            p.performCollisionDetection(physicsClientId=self.client)

    def load(self, name: str) -> float:
        """The force (mN) the weld of a sleeping part carries: at rest, its weight."""
        force = p.getConstraintState(self.asleep[name].constraint, physicsClientId=self.client)[:3]
        return math.hypot(*force)

    def supports(self, name: str) -> list[tuple[int, int]]:
        """(body, link) a sleeping part rests on (empty when awake)."""
        sleeping = self.asleep.get(name)
        return list(sleeping.supports) if sleeping else []

    def _sleep(self, name: str, body: int) -> None:
        """Weld the part to what carries most of it, unless something presses on it from above
        (a needle dispensing on it: it acts on the part, and the part must answer)."""
        contacts = p.getContactPoints(bodyA=body, physicsClientId=self.client)
        if not contacts:  # still in the air (the top of a throw): nothing to rest on
            return
        force: dict[tuple[int, int], float] = {}
        up: dict[tuple[int, int], float] = {}
        for c in contacts:  # c[7]: the normal on the other body, towards this part; c[9]: its force
            force[(c[2], c[4])] = force.get((c[2], c[4]), 0.0) + c[9]
            up[(c[2], c[4])] = up.get((c[2], c[4]), 0.0) + c[9] * c[7][2]
        if any(up[k] < -PRESSES * force[k] for k in force):
            return
        carrier = max(up, key=up.get)
        if up[carrier] <= 0:
            return
        others = sorted(k for k in force if k != carrier)
        self.asleep[name] = Asleep(weld(self.client, carrier[0], carrier[1], body), [carrier, *others])
        for other, link in force:
            p.setCollisionFilterPair(other, body, link, -1, 0, physicsClientId=self.client)

    def _moving(self, body: int, link: int) -> bool:
        if link < 0:
            v, w = p.getBaseVelocity(body, physicsClientId=self.client)
        else:
            v, w = p.getLinkState(body, link, computeLinkVelocity=1, physicsClientId=self.client)[6:8]
        return math.hypot(*v) >= self.speed or math.degrees(math.hypot(*w)) >= self.speed

    def _approached(self, name: str, body: int) -> bool:
        """Something other than the part and what it touched within ``margin`` of its bounding box,
        or one of those (but its carrier) moving: a finger opening, a neighbour pushed."""
        supports = self.asleep[name].supports
        if any(self._moving(b, link) for b, link in supports[1:]):  # all but its carrier
            return True
        lo, hi = p.getAABB(body, -1, physicsClientId=self.client)
        lo, hi = [v - self.margin for v in lo], [v + self.margin for v in hi]
        near = p.getOverlappingObjects(lo, hi, physicsClientId=self.client) or ()
        touched = {b for b, _ in supports}
        return any(b != body and b not in touched for b, _ in near)
