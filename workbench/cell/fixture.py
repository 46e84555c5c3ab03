"""A clamping fixture (IO): on `clamp`, every listed part that touches the fixture's link is held
to it where it lies; `release` lets them go. A fixture on a stage's plate moves its parts with it.
A clamped part and the link are one rigid assembly: their contact is left out while clamped (the
weld carries the load, and a part's resting contacts would cost most of a physics step)."""

from __future__ import annotations

import pybullet as p

from workbench.cell.weld import weld


class Fixture:
    def __init__(self, name: str, body: int, link: int, parts: dict[str, int], client: int):
        self.name, self.body, self.link, self.parts, self.client = name, body, link, parts, client
        self.clamped: dict[str, int] = {}  # part -> constraint
        self.before_clamp = None  # called first: wakes parts at rest (workbench.cell.rest), so they touch again

    @property
    def closed(self) -> bool:
        return bool(self.clamped)

    def clamp(self) -> list[str]:
        """Clamp the touching parts; returns their names."""
        if self.before_clamp is not None:
            self.before_clamp()
        for name, part in self.parts.items():
            if name not in self.clamped and p.getContactPoints(self.body, part, linkIndexA=self.link,
                                                               physicsClientId=self.client):
                self.clamped[name] = weld(self.client, self.body, self.link, part)
                self._collide(part, False)
        return sorted(self.clamped)

    def release(self) -> None:
        for name, constraint in self.clamped.items():
            p.removeConstraint(constraint, physicsClientId=self.client)
            self._collide(self.parts[name], True)
        self.clamped = {}

    def _collide(self, part: int, enable: bool) -> None:
        p.setCollisionFilterPair(self.body, part, self.link, -1, int(enable), physicsClientId=self.client)
