"""Parts catalog: each kind has a config schema and a builder that returns a BodySpec.

Add a kind by writing both and registering them in ``CATALOG``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from omegaconf import OmegaConf
from omegaconf.errors import OmegaConfBaseException

from workbench.cell.geometry import BodySpec, Shape, centred
from workbench.errors import ConfigError

HULL_MARGIN = 1e-3  # mm: Bullet grows convex hulls outward by ~1e-3 units; holes compensate


@dataclass
class PartConfig:
    kind: str = "peg"
    position: list[float] = field(default_factory=lambda: [0.0, 0.0])  # mm, on its support
    support: str = ""  # what it rests on at the start: "" = the table, else a part (e.g. a tray) or a
    #              manipulator link frame (e.g. mam/palm); position is then relative to its centre
    yaw: float = 0.0  # deg
    color: list[float] = field(default_factory=lambda: [0.8, 0.5, 0.2, 1.0])
    friction: float = 0.5  # Bullet multiplies the two bodies' coefficients
    held_by: str = ""  # a manipulator whose gripper holds the part at the start (then no support)
    hold: str = "grip"  # a part held_by a gripper or resting on a manipulator link (support) is held by:
    #                     grip = a weld (the grasp, a fixture's clamp), which opening releases; rigid = a fixed
    #                     link of that manipulator's chain, never released (Bullet solves a chain's joints
    #                     exactly, a weld iteratively with the contacts: under a tilted insertion a weld turns
    #                     ~0.3° and the parts slide in where rigid ones jam)
    inertia_scale: float = 1.0  # multiplies the rotational inertia: a gram part welded between heavy
    #                             links makes Bullet's iterative solver give way (welds turn ~0.3° under
    #                             50 mN); 100 keeps them rigid. Quasi-static motions are unaffected.


@dataclass
class PegConfig(PartConfig):
    shape: str = "cylinder"  # cylinder | box (square section)
    radius: float = 4.0  # mm (half width for a box)
    length: float = 30.0  # mm
    chamfer: float = 0.0  # mm x 45° at the top end (cylinders)
    visual_segments: int = 0  # cylinders: drawn as a prism of this many sides (>= 3; collision stays
    #                           the exact cylinder); 0 = the renderer's own, coarser tessellation
    mass: float = 0.02  # kg


@dataclass(frozen=True)
class DrawnCylinder(Shape):
    """A cylinder (kind "cylinder", size (radius, length)) that collides as the exact primitive but
    is drawn as a ``segments``-sided prism mesh: TinyRenderer tessellates a primitive cylinder
    coarsely, and under a microscope its silhouette steps by pixels. The recorded scene keeps the
    exact cylinder."""

    segments: int = 96

    def drawn(self) -> Shape:
        r, length = self.size
        ring = [(r * math.cos(2 * math.pi * k / self.segments), r * math.sin(2 * math.pi * k / self.segments), z)
                for z in (-length / 2, length / 2) for k in range(self.segments)]
        return Shape("convex", vertices=tuple(ring), position=self.position, orientation=self.orientation,
                     color=self.color)


@dataclass
class HoleConfig(PartConfig):
    radius: float = 4.0  # mm, nominal radius of the peg it takes
    clearance: float = 0.1  # mm, diametral: hole diameter minus peg diameter
    depth: float = 20.0  # mm, through the block down to the table
    wall: float = 10.0  # mm, wall thickness
    chamfer: float = 0.5  # mm x 45° at the entry (0 = sharp edge)
    chamfer_bottom: float = 0.0  # mm x 45° at the bottom: the entry of a ring pushed down over a peg
    segments: int = 24  # flat wall faces around the hole (4 = square hole)
    mass: float = 0.0  # kg; 0 = fixed where it is placed (a block), > 0 = a loose part
    color: list[float] = field(default_factory=lambda: [0.35, 0.45, 0.6, 1.0])


@dataclass
class BlockConfig(PartConfig):
    size: list[float] = field(default_factory=lambda: [40.0, 40.0, 10.0])  # mm
    mass: float = 0.0  # kg; 0 = fixed (a tray, an obstacle)
    color: list[float] = field(default_factory=lambda: [0.55, 0.55, 0.5, 1.0])


def block(name: str, cfg: BlockConfig) -> BodySpec:
    shape = Shape("box", tuple(s / 2 for s in cfg.size), color=tuple(cfg.color))
    return BodySpec(name, (shape,), mass=cfg.mass, friction=cfg.friction,
                    extra={"bottom_offset": cfg.size[2] / 2, "height": cfg.size[2], "radius": cfg.size[0] / 2,
                           "outer_radius": max(cfg.size[:2]) / 2})


def peg(name: str, cfg: PegConfig) -> BodySpec:
    color = tuple(cfg.color)
    c = cfg.chamfer
    if not 0 <= c < min(cfg.radius, cfg.length / 2):
        raise ConfigError(f"cell.parts.{name}.chamfer", f"got {c}, expected 0 <= chamfer < radius and length / 2")
    if cfg.visual_segments and (cfg.visual_segments < 3 or cfg.shape != "cylinder"):
        raise ConfigError(f"cell.parts.{name}.visual_segments",
                          f"got {cfg.visual_segments}, expected 0 or >= 3 (for a cylinder)")

    def cylinder(radius, length, position=(0.0, 0.0, 0.0)):
        if cfg.visual_segments:
            return DrawnCylinder("cylinder", (radius, length), position=position, color=color,
                                 segments=cfg.visual_segments)
        return Shape("cylinder", (radius, length), position=position, color=color)

    if cfg.shape == "cylinder" and c == 0:
        shapes = (cylinder(cfg.radius, cfg.length),)
    elif cfg.shape == "cylinder":  # a 48-sided frustum for the chamfer on top, an exact cylinder below
        body = cylinder(cfg.radius, cfg.length - c, position=(0.0, 0.0, -c / 2))
        top, n = cfg.length / 2, 48
        ring = [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), z)
                for r, z in ((cfg.radius - HULL_MARGIN, top - c), (cfg.radius - c, top)) for k in range(n)]
        shapes = (Shape("convex", vertices=tuple(ring), color=color), body)
    elif cfg.shape == "box" and c == 0:
        shapes = (Shape("box", (cfg.radius, cfg.radius, cfg.length / 2), color=color),)
    elif cfg.shape == "box":
        raise ConfigError(f"cell.parts.{name}.chamfer", "expected 0 for a box peg (chamfers are for cylinders)")
    else:
        raise ConfigError(f"cell.parts.{name}.shape", f"got {cfg.shape!r}, expected cylinder or box")
    shapes, centroid = centred(shapes)  # the chamfer moves it a little below the middle
    return BodySpec(name, shapes, mass=cfg.mass, friction=cfg.friction,
                    extra={"bottom_offset": cfg.length / 2 + centroid[2], "height": cfg.length,
                           "radius": cfg.radius, "outer_radius": cfg.radius})


def hole(name: str, cfg: HoleConfig) -> BodySpec:
    """A block with a polygonal through-hole: one convex wall segment per hole face.

    Each face is flat at distance R = radius + clearance/2 from the axis (the polygon's corners lie
    further out, so the clearance is never smaller than stated), with a 45° chamfer at the entry
    (and one at the bottom for a ring that goes down over a peg).
    """
    if cfg.segments < 3:
        raise ConfigError(f"cell.parts.{name}.segments", f"got {cfg.segments}, expected >= 3")
    for key in ("chamfer", "chamfer_bottom"):
        if not 0 <= getattr(cfg, key) < min(cfg.wall, cfg.depth / 2):
            raise ConfigError(f"cell.parts.{name}.{key}",
                              f"got {getattr(cfg, key)}, expected 0 <= {key} < wall and depth / 2")
    inner = cfg.radius + cfg.clearance / 2 + HULL_MARGIN
    outer = inner + cfg.wall
    half = math.pi / cfg.segments
    h, c, cb = cfg.depth, cfg.chamfer, cfg.chamfer_bottom

    def corners(flat: float, z: float, centre: float) -> list[tuple[float, float, float]]:
        r = flat / math.cos(half)
        return [(r * math.cos(centre + s * half), r * math.sin(centre + s * half), z) for s in (-1, 1)]

    shapes = []
    for k in range(cfg.segments):
        theta = 2 * math.pi * k / cfg.segments
        pts = (corners(inner + cb, 0.0, theta) + (corners(inner, cb, theta) if cb > 0 else [])
               + corners(outer, 0.0, theta) + corners(outer, h, theta)
               + corners(inner + c, h, theta) + (corners(inner, h - c, theta) if c > 0 else []))
        shapes.append(Shape("convex", vertices=tuple(pts), color=tuple(cfg.color)))
    shapes, centroid = centred(tuple(shapes))  # about half way up
    return BodySpec(name, shapes, mass=cfg.mass, friction=cfg.friction,
                    extra={"bottom_offset": centroid[2], "height": h, "radius": inner - HULL_MARGIN,
                           "outer_radius": outer - HULL_MARGIN})


CATALOG: dict[str, tuple[type, Callable]] = {"peg": (PegConfig, peg), "hole": (HoleConfig, hole),
                                             "block": (BlockConfig, block)}


def build_part(name: str, node) -> tuple[BodySpec, PartConfig]:
    """Validate one ``cell.parts.<name>`` node against its kind's schema and build it."""
    key = f"cell.parts.{name}"
    kind = OmegaConf.select(node, "kind") if OmegaConf.is_config(node) else dict(node).get("kind")
    if kind not in CATALOG:
        raise ConfigError(f"{key}.kind", f"unknown part kind {kind!r}, expected one of: "
                          + ", ".join(sorted(CATALOG)))
    schema, builder = CATALOG[kind]
    try:
        cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(schema), node))
    except OmegaConfBaseException as exc:
        sub = getattr(exc, "full_key", "") or ""
        raise ConfigError(f"{key}.{sub}".rstrip("."), str(exc).splitlines()[0]) from None
    return builder(name, cfg), cfg
