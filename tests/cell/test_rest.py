"""Parts at rest (``physics.rest``, workbench.cell.rest) on the real PyBullet world: a part that lies
still is welded where it lies and its resting contacts leave the solver; it keeps its pose; anything
coming near wakes it; a fixture clamps it as if awake; off by default."""

import numpy as np
import pybullet as p
import pytest
from omegaconf import open_dict

from workbench.cell import Cell
from workbench.config import FixtureConfig
from workbench.errors import ConfigError


def _cell(config, *overrides: str) -> Cell:
    cfg = config("physics.rest.after=0.1", *overrides)
    return Cell(cfg.physics, cfg.cell, seed=0)


def _position(cell: Cell, name: str) -> np.ndarray:
    return np.asarray(cell.parts[name].pose()[0])


def test_a_part_lying_still_sleeps_welded_where_it_lies_without_its_resting_contacts(config):
    with _cell(config) as cell:
        peg = cell.parts["peg"]
        assert p.getContactPoints(peg.body, cell.table, physicsClientId=cell.client)  # resting on the table
        cell.settle(0.3)
        assert set(cell.resting.asleep) >= {"peg"}
        assert cell.resting.supports("peg") == [(cell.table, -1)]
        assert not p.getContactPoints(peg.body, cell.table, physicsClientId=cell.client)
        weight = peg.spec.mass * cell.physics.gravity  # mN (kg · mm/s²)
        assert cell.resting.load("peg") == pytest.approx(weight, rel=0.05)  # the weld carries its weight
        before = _position(cell, "peg")
        cell.settle(1.0)
        assert np.abs(_position(cell, "peg") - before).max() < 1e-3  # mm: still where it lay


def test_it_lies_where_it_would_have_lain_awake(config):
    awake = config()
    with Cell(awake.physics, awake.cell, seed=0) as cell:
        cell.settle(1.0)
        reference = _position(cell, "peg")
    with _cell(config) as cell:
        cell.settle(1.0)
        assert "peg" in cell.resting.asleep
        assert np.abs(_position(cell, "peg") - reference).max() < 1e-3  # mm


def test_a_part_something_presses_on_from_above_stays_awake_and_sleeps_once_it_is_gone(config):
    with _cell(config, "cell.parts.peg.length=8") as cell:  # squat: it stands still with a weight on it
        peg, c = cell.parts["peg"], cell.client
        (x, y, _), _ = peg.pose()
        box = p.createMultiBody(baseMass=0.05, baseCollisionShapeIndex=p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[3, 3, 1], physicsClientId=c), basePosition=[x, y, peg.top + 1.0],
            physicsClientId=c)  # a 50 g weight on the peg's top face
        cell.settle(0.5)
        assert p.getContactPoints(box, peg.body, physicsClientId=c)
        assert "peg" not in cell.resting.asleep  # still, but pressed from above: awake
        p.removeBody(box, physicsClientId=c)
        cell.settle(0.3)
        assert "peg" in cell.resting.asleep and cell.resting.supports("peg") == [(cell.table, -1)]


def test_a_body_coming_near_wakes_it_and_its_contacts_are_back(config):
    with _cell(config) as cell:
        peg, hole = cell.parts["peg"], cell.parts["hole"]
        cell.settle(0.3)
        assert "peg" in cell.resting.asleep
        lo, hi = p.getAABB(peg.body, -1, physicsClientId=cell.client)
        hole_lo, hole_hi = p.getAABB(hole.body, -1, physicsClientId=cell.client)
        (x, y, z), orn = hole.pose()
        gap = 0.1  # mm between the two boxes, inside the 0.2 mm margin
        p.resetBasePositionAndOrientation(hole.body, (x - (hole_lo[0] - hi[0]) + gap, y - (hole_lo[1] - lo[1]), z),
                                          orn, physicsClientId=cell.client)
        cell.step()
        assert "peg" not in cell.resting.asleep
        cell.step()
        assert p.getContactPoints(peg.body, cell.table, physicsClientId=cell.client)


def test_a_fixture_clamps_a_sleeping_part(config):
    cfg = config("physics.rest.after=0.1")
    with open_dict(cfg):
        cfg.cell.fixtures["vise"] = FixtureConfig(link="table", parts=["peg"])
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        cell.settle(0.3)
        assert "peg" in cell.resting.asleep
        assert cell.fixtures["vise"].clamp() == ["peg"]
        assert "peg" not in cell.resting.asleep
        cell.settle(0.3)
        assert "peg" not in cell.resting.asleep  # clamped: held, not asleep


def test_off_by_default_and_bad_settings_name_the_key(config):
    default = config()
    with Cell(default.physics, default.cell, seed=0) as cell:
        cell.settle(0.3)
        assert cell.resting is None
    bad = config("physics.rest.after=0.1", "physics.rest.speed=0")
    with pytest.raises(ConfigError, match=r"^physics.rest: .*expected after >= 0 s"):
        Cell(bad.physics, bad.cell, seed=0)
