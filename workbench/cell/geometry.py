"""Primitive shapes shared by the simulator (collision + visual) and the recordings (scene).

A body is a list of shapes in its own frame. The same list builds the PyBullet body and the
``/scene`` entities, so what a viewer draws is what the solver collides.
"""

from __future__ import annotations

import hashlib
import math
import os
import tempfile
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial import ConvexHull

IDENTITY = (0.0, 0.0, 0.0, 1.0)
MESH_CACHE = Path(tempfile.gettempdir()) / "workbench-meshes"
MAX_CHILDREN = 16  # createCollisionShapeArray silently keeps only the first 16 children


def _cached(text: str) -> str:
    """A mesh file in a cache folder, named by its content."""
    path = MESH_CACHE / f"{hashlib.sha1(text.encode()).hexdigest()[:16]}.obj"
    if not path.exists():
        MESH_CACHE.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)  # atomic: parallel jobs may write the same mesh
    return str(path)


def _wavefront(meshes: list[tuple[np.ndarray, np.ndarray]]) -> str:
    """Flat-shaded triangle meshes (vertices (n, 3), outward triangles (m, 3)) as one cached OBJ
    file, one object each when there are several."""
    lines, vertices, faces = [], 0, 0
    for i, (pts, tris) in enumerate(meshes):
        corners = pts[tris]
        normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        if len(meshes) > 1:
            lines.append(f"o part{i}")
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in pts]
        lines += [f"vn {x:.9g} {y:.9g} {z:.9g}" for x, y, z in normals]
        lines += [f"f {a}//{k} {b}//{k} {c}//{k}"
                  for k, (a, b, c) in enumerate(tris + 1 + vertices, start=faces + 1)]
        vertices, faces = vertices + len(pts), faces + len(tris)
    return _cached("\n".join(lines) + "\n")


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
        drawn = self.drawn()
        return p.createVisualShape(physicsClientId=client, rgbaColor=drawn.color, **drawn._args("length"))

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
        return _wavefront([self.triangles()])

    def drawn(self) -> "Shape":
        """The shape as the renderer draws it (a subclass may draw a finer mesh than it collides)."""
        return self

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


def _rotation(shape: Shape) -> np.ndarray:
    return np.array(p.getMatrixFromQuaternion(shape.orientation)).reshape(3, 3)


def _second_moment(shape: Shape) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume, centroid (3,) and second moment about the centroid (3, 3) of one shape, in its frame."""
    if shape.kind == "box":
        a = np.asarray(shape.size, float)
        volume = 8 * a.prod()
        return volume, np.zeros(3), np.diag(volume * a ** 2 / 3)
    if shape.kind == "cylinder":
        r, length = shape.size
        volume = math.pi * r * r * length
        return volume, np.zeros(3), np.diag([volume * r * r / 4, volume * r * r / 4, volume * length ** 2 / 12])
    pts, tris = shape.triangles()  # convex: tetrahedra from an inner point to every outward face
    o = pts.mean(axis=0)
    v = pts[tris] - o  # (m, 3 corners, 3)
    vols = np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])) / 6
    volume = vols.sum()
    sums = v.sum(axis=1)
    centroid = (vols[:, None] * sums / 4).sum(axis=0) / volume
    moment = np.einsum("t,tki,tkj->ij", vols, v, v) + np.einsum("t,ti,tj->ij", vols, sums, sums)
    moment = moment / 20 - volume * np.outer(centroid, centroid)
    return volume, centroid + o, moment


def mass_properties(shapes: tuple[Shape, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Volume (mm^3), centroid (3,) and inertia tensor per unit density about the centroid (3, 3) of
    a union of non-overlapping shapes, in the body frame."""
    parts = []
    for s in shapes:
        volume, c, moment = _second_moment(s)
        rot = _rotation(s)
        parts.append((volume, rot @ c + np.asarray(s.position), rot @ moment @ rot.T))
    volume = sum(v for v, _, _ in parts)
    centroid = sum(v * c for v, c, _ in parts) / volume
    moment = sum(m + v * np.outer(c - centroid, c - centroid) for v, c, m in parts)
    return volume, centroid, np.trace(moment) * np.eye(3) - moment


def centred(shapes: tuple[Shape, ...]) -> tuple[tuple[Shape, ...], np.ndarray]:
    """The shapes moved so that their centroid is the body origin (Bullet's base frame is the centre
    of mass), and the centroid they had."""
    centroid = mass_properties(shapes)[1]
    return tuple(replace(s, position=tuple((np.asarray(s.position) - centroid).tolist())) for s in shapes), centroid


def compound_obj(shapes: tuple[Shape, ...]) -> str:
    """Convex shapes as one Wavefront OBJ of one object each (Bullet loads it as a compound of
    convex hulls), vertices placed in the body frame; cached by content like ``Shape.obj_file``."""
    meshes = []
    for s in shapes:
        pts, tris = s.triangles()
        meshes.append((pts @ _rotation(s).T + np.asarray(s.position), tris))
    return _wavefront(meshes)


def compound(client: int, shapes: tuple[Shape, ...], kind: str) -> int:
    """One collision or visual shape for a body of several shapes: a compound, so that the body is
    one rigid body (a multibody with a link per shape costs ~2-3x per step in contact)."""
    if len(shapes) == 1:
        return shapes[0].collision(client) if kind == "collision" else shapes[0].visual(client)
    drawn = shapes if kind == "collision" else tuple(s.drawn() for s in shapes)
    if all(s.kind == "convex" for s in drawn):
        mesh = dict(shapeType=p.GEOM_MESH, fileName=compound_obj(drawn), physicsClientId=client)
        return p.createCollisionShape(**mesh) if kind == "collision" else \
            p.createVisualShape(rgbaColor=shapes[0].color, **mesh)
    if len(drawn) > MAX_CHILDREN:
        raise ValueError(f"{len(drawn)} shapes of mixed kinds in one body: Bullet keeps only {MAX_CHILDREN} "
                         "children of a shape array (convex shapes alone have no limit)")
    args = [s._args("height" if kind == "collision" else "length") for s in drawn]
    frame = "collision" if kind == "collision" else "visual"
    arrays = dict(shapeTypes=[a["shapeType"] for a in args],
                  radii=[a.get("radius", 0.0) for a in args],
                  halfExtents=[a.get("halfExtents", (0.0, 0.0, 0.0)) for a in args],
                  lengths=[a.get("height", a.get("length", 0.0)) for a in args],
                  fileNames=[s.obj_file() if s.kind == "convex" else "" for s in drawn],
                  meshScales=[(1.0, 1.0, 1.0)] * len(args),
                  **{f"{frame}FramePositions": [s.position for s in drawn],
                     f"{frame}FrameOrientations": [s.orientation for s in drawn]},
                  physicsClientId=client)
    return p.createCollisionShapeArray(**arrays) if kind == "collision" else p.createVisualShapeArray(**arrays)


def create_body(client: int, spec: BodySpec, position, orientation=IDENTITY) -> int:
    """One PyBullet rigid body from a spec: its shapes as one compound collision and visual shape,
    the mass spread uniformly over their volume (inertia from the geometry, about the centroid)."""
    if spec.mass > 0:
        volume, centroid, inertia = mass_properties(spec.shapes)
        if np.abs(centroid).max() > 1e-6:
            raise ValueError(f"body {spec.name}: centroid at {centroid.round(6).tolist()} mm, expected the body "
                             "origin (Bullet's base frame is the centre of mass; see geometry.centred)")
    body = p.createMultiBody(baseMass=spec.mass, baseCollisionShapeIndex=compound(client, spec.shapes, "collision"),
                             baseVisualShapeIndex=compound(client, spec.shapes, "visual"),
                             basePosition=position, baseOrientation=orientation, physicsClientId=client)
    if len(spec.shapes) > 1:  # a shape array has no colours of its own
        p.changeVisualShape(body, -1, rgbaColor=spec.shapes[0].color, physicsClientId=client)
    # maxJointVelocity also caps a free body's speed (default 100 units/s = 0.1 m/s here)
    p.changeDynamics(body, -1, lateralFriction=spec.friction, restitution=0.0, maxJointVelocity=1e5,
                     physicsClientId=client)
    if spec.mass > 0:
        p.changeDynamics(body, -1, localInertiaDiagonal=(spec.mass / volume * np.diag(inertia)).tolist(),
                         physicsClientId=client)
    return body
