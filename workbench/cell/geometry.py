"""Primitive shapes shared by the simulator (collision + visual) and the recordings (scene).

A body is a list of shapes in its own frame. The same list builds the PyBullet body and the
``/scene`` entities, so what a viewer draws is what the solver collides.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial import ConvexHull

IDENTITY = (0.0, 0.0, 0.0, 1.0)
MESH_CACHE = Path(tempfile.gettempdir()) / "workbench-meshes"


@dataclass(frozen=True)
class Shape:
    kind: str  # box | cylinder | convex
    size: tuple[float, ...] = ()  # box: half extents; cylinder: (radius, length)
    vertices: tuple[tuple[float, float, float], ...] = ()  # convex: hull points
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)  # mm, in the body frame
    orientation: tuple[float, float, float, float] = IDENTITY  # xyzw
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)

    def collision(self, client: int) -> int:
        return p.createCollisionShape(physicsClientId=client, **self._args("height"))

    def visual(self, client: int) -> int:
        return p.createVisualShape(physicsClientId=client, rgbaColor=self.color, **self._args("length"))

    def _args(self, cylinder_length_key: str) -> dict:
        # PyBullet names a cylinder's length `height` for collision and `length` for visual shapes.
        frame = dict(collisionFramePosition=self.position, collisionFrameOrientation=self.orientation) \
            if cylinder_length_key == "height" else \
            dict(visualFramePosition=self.position, visualFrameOrientation=self.orientation)
        if self.kind == "box":
            return dict(shapeType=p.GEOM_BOX, halfExtents=self.size, **frame)
        if self.kind == "cylinder":
            radius, length = self.size
            return {"shapeType": p.GEOM_CYLINDER, "radius": radius, cylinder_length_key: length, **frame}
        if self.kind == "convex" and cylinder_length_key == "height":
            return dict(shapeType=p.GEOM_MESH, vertices=[list(v) for v in self.vertices], **frame)
        if self.kind == "convex":  # visual meshes come from a file: the EGL renderer draws no other
            return dict(shapeType=p.GEOM_MESH, fileName=self.obj_file(), **frame)
        raise ValueError(f"unknown shape kind {self.kind!r}")

    def obj_file(self) -> str:
        """The convex shape as a flat-shaded Wavefront OBJ in a cache folder, named by its content."""
        pts, tris = self.triangles()
        corners = pts[tris]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in pts]
        lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in normals]
        lines += [f"f {a + 1}//{i + 1} {b + 1}//{i + 1} {c + 1}//{i + 1}" for i, (a, b, c) in enumerate(tris)]
        text = "\n".join(lines) + "\n"
        path = MESH_CACHE / f"{hashlib.sha1(text.encode()).hexdigest()[:16]}.obj"
        if not path.exists():
            MESH_CACHE.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)  # atomic: parallel jobs may write the same mesh
        return str(path)

    def triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """Vertices (n, 3) and outward triangles (m, 3) of a convex shape, in its local frame."""
        pts = np.asarray(self.vertices, dtype=float)
        hull = ConvexHull(pts)
        tris = hull.simplices.copy()
        centre = pts.mean(axis=0)
        for i, (a, b, c) in enumerate(tris):
            normal = np.cross(pts[b] - pts[a], pts[c] - pts[a])
            if np.dot(normal, pts[a] - centre) < 0:
                tris[i] = (a, c, b)
        return pts, tris


@dataclass(frozen=True)
class BodySpec:
    """A rigid body: shapes in its frame, a mass (0 = static) and a friction coefficient."""

    name: str
    shapes: tuple[Shape, ...]
    mass: float = 0.0
    friction: float = 0.5
    extra: dict = field(default_factory=dict, compare=False)


def create_body(client: int, spec: BodySpec, position, orientation=IDENTITY) -> int:
    """A PyBullet body from a spec: shape 0 as the base, further shapes as fixed links.

    (``createCollisionShapeArray`` silently keeps only 16 children, so compounds are links.)
    """
    first, rest = spec.shapes[0], spec.shapes[1:]
    if first.position != (0.0, 0.0, 0.0) or first.orientation != IDENTITY:
        raise ValueError(f"body {spec.name}: the first shape must sit at the body origin")
    share = spec.mass / len(spec.shapes)
    body = p.createMultiBody(
        baseMass=share,
        baseCollisionShapeIndex=first.collision(client),
        baseVisualShapeIndex=first.visual(client),
        basePosition=position,
        baseOrientation=orientation,
        linkMasses=[share] * len(rest),
        linkCollisionShapeIndices=[s.collision(client) for s in rest],
        linkVisualShapeIndices=[s.visual(client) for s in rest],
        linkPositions=[(0.0, 0.0, 0.0)] * len(rest),  # each shape carries its own offset (collision and visual frames)
        linkOrientations=[IDENTITY] * len(rest),
        linkInertialFramePositions=[(0, 0, 0)] * len(rest),
        linkInertialFrameOrientations=[IDENTITY] * len(rest),
        linkParentIndices=[0] * len(rest),
        linkJointTypes=[p.JOINT_FIXED] * len(rest),
        linkJointAxis=[(0, 0, 1)] * len(rest),
        physicsClientId=client,
    )
    for link in range(-1, len(rest)):
        # maxJointVelocity also caps a free body's speed (default 100 units/s = 0.1 m/s here)
        p.changeDynamics(body, link, lateralFriction=spec.friction, restitution=0.0,
                         maxJointVelocity=1e5, physicsClientId=client)
    return body
