"""Bodies as one rigid body: mass properties from the geometry, compounds of any number of convex
shapes, the centre of mass as the body frame."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from workbench.cell.geometry import BodySpec, Shape, centred, create_body, mass_properties
from workbench.cell.parts import HULL_MARGIN, HoleConfig, PegConfig, hole, peg


@pytest.fixture()
def client():
    c = p.connect(p.DIRECT)
    yield c
    p.disconnect(c)


def test_mass_properties_of_primitives_and_hulls_match_the_formulas():
    box = Shape("box", (1.0, 2.0, 3.0), position=(5.0, 0.0, 0.0))
    volume, centroid, inertia = mass_properties((box,))
    assert volume == pytest.approx(48.0) and centroid == pytest.approx([5, 0, 0])
    assert np.diag(inertia) / volume == pytest.approx([(16 + 36) / 12, (4 + 36) / 12, (4 + 16) / 12])
    corners = tuple((x, y, z) for x in (-1, 1) for y in (-2, 2) for z in (-3, 3))  # the same box as a hull
    hull = mass_properties((Shape("convex", vertices=corners, position=(5.0, 0.0, 0.0)),))
    for a, b in zip(hull, (volume, centroid, inertia)):
        np.testing.assert_allclose(a, b, atol=1e-9)
    r, length = 2.0, 6.0
    volume, _, inertia = mass_properties((Shape("cylinder", (r, length)),))
    assert volume == pytest.approx(math.pi * r * r * length)
    assert np.diag(inertia) / volume == pytest.approx([(3 * r * r + length ** 2) / 12] * 2 + [r * r / 2])


def test_a_hole_is_one_rigid_body_with_a_ring_s_inertia(client):
    cfg = HoleConfig(radius=4.0, clearance=0.1, depth=12.0, wall=6.0, chamfer=0.0, segments=24, mass=0.05)
    spec = hole("basal", cfg)
    body = create_body(client, spec, (0, 0, 0))
    assert p.getNumJoints(body, physicsClientId=client) == 0
    assert len(p.getCollisionShapeData(body, -1, physicsClientId=client)) == 24  # no 16-child limit
    mass, _, diagonal = p.getDynamicsInfo(body, -1, physicsClientId=client)[:3]
    inner = cfg.radius + cfg.clearance / 2 + HULL_MARGIN
    outer = inner + cfg.wall
    # a 24-gon ring: within 1 % of the round ring of the faces' radii
    ring = [mass * (3 * (inner ** 2 + outer ** 2) + cfg.depth ** 2) / 12] * 2 + [mass * (inner ** 2 + outer ** 2) / 2]
    assert mass == pytest.approx(0.05) and diagonal == pytest.approx(ring, rel=0.01)
    # the body frame is the centre of mass, half way up; the bottom sits bottom_offset below it
    low, high = p.getAABB(body, physicsClientId=client)
    assert spec.extra["bottom_offset"] == pytest.approx(cfg.depth / 2)
    assert low[2] == pytest.approx(-spec.extra["bottom_offset"], abs=3 * HULL_MARGIN)
    assert high[2] == pytest.approx(cfg.depth - spec.extra["bottom_offset"], abs=3 * HULL_MARGIN)


def test_a_chamfered_peg_is_centred_on_its_centroid(client):
    spec = peg("peg", PegConfig(radius=1.35, length=10.0, chamfer=0.1, mass=0.001, visual_segments=96))
    assert mass_properties(spec.shapes)[1] == pytest.approx([0, 0, 0], abs=1e-9)
    assert 0 < 5.0 - spec.extra["bottom_offset"] < 0.01  # the chamfer takes a little off the top
    body = create_body(client, spec, (0, 0, 0))
    assert len(p.getCollisionShapeData(body, -1, physicsClientId=client)) == 2  # exact cylinder + frustum


def test_a_body_off_its_centroid_is_refused_with_the_way_out(client):
    shapes = (Shape("box", (1, 1, 1)), Shape("box", (1, 1, 1), position=(0.0, 0.0, 2.0)))
    with pytest.raises(ValueError, match="body stack: centroid at .*geometry.centred"):
        create_body(client, BodySpec("stack", shapes, mass=1.0), (0, 0, 0))
    moved, centroid = centred(shapes)
    assert centroid == pytest.approx([0, 0, 1]) and moved[1].position == (0.0, 0.0, 1.0)
    assert create_body(client, BodySpec("stack", moved, mass=1.0), (0, 0, 0)) >= 0
