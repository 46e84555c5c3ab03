"""Contact that jams and complies, in the insertion study's cell (seed 001, Table II): the sleeve and
the cavity rigid in their manipulators' chains (``hold: rigid``), stiff stages, a 60-face bore with
5 µm radial clearance. A 0.5° tilt jams where two-point geometry says (depth 2c / sin θ), aligned
it slides in without force, and a compliant wrist lets the tilted sleeve slide past the jam."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.cell import Cell
from workbench.config import WristConfig
from workbench.experiments.precision.teacher import end_point, move_by, settle_all

TILT = 0.5  # deg, attitude settings B-E
STEP = 0.025  # mm per position step down
DEPTH = 1.6  # mm commanded into the cavity, past the jam


def descend(config, tilt_deg: float, wrist: WristConfig | None = None) -> dict:
    """The sleeve's bottom centred 0.1 mm over the cavity's top (manipulator 3 tilting the cavity),
    then stepped down under position control; per step, the depth reached and the contact force."""
    cfg = config("experiment=insertion_stiffness")
    cfg.cell.manipulators.m1.wrist = wrist
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        sleeve, cavity = cell.parts["sleeve"], cell.parts["cavity"]
        m1 = cell.manipulators["m1"]
        cell.manipulators["m3"].move(rx=tilt_deg)
        settle_all(cell)
        for _ in range(2):
            move_by(m1, **dict(zip("xyz", end_point(cavity, "top") + [0, 0, 0.1] - end_point(sleeve, "bottom"))))
            settle_all(cell)
        commanded, depth, force = [], [], []
        for k in range(1, int(round((DEPTH + 0.1) / STEP)) + 1):
            move_by(m1, z=-STEP)
            cell.settle(0.03)
            commanded.append(k * STEP - 0.1)
            depth.append(end_point(cavity, "top")[2] - end_point(sleeve, "bottom")[2])
            force.append(cell.contact_force("sleeve", "cavity"))
        cell.settle(0.2)  # the last step's move done
        final = end_point(cavity, "top")[2] - end_point(sleeve, "bottom")[2]
        clearance = cfg.cell.parts.sleeve.clearance / 2  # radial
    return {"commanded": np.array(commanded), "depth": np.array(depth), "force": np.array(force), "c": clearance,
            "final": final}


@pytest.fixture(scope="module")
def tilted(config):
    return descend(config, TILT)


def test_a_tilted_rigid_sleeve_jams_at_the_two_point_depth(tilted):
    predicted = 2 * tilted["c"] / math.sin(math.radians(TILT))  # 1.15 mm
    jammed = np.flatnonzero(tilted["force"] > 300.0)  # mN
    assert len(jammed), tilted["force"].max()
    jam = tilted["depth"][jammed[0]]
    assert abs(jam - predicted) < 0.2 * predicted, (jam, predicted)
    before = tilted["depth"] < 0.9 * predicted  # one-point contact: the sleeve slides along one wall
    assert tilted["force"][before].max() < 200.0
    assert tilted["force"].max() > 1000.0  # the stiff stage drives on into the jam: newtons
    # and the sleeve stays short of its command: the stage's spring takes up the rest
    assert DEPTH - tilted["final"] > 0.03


def test_an_aligned_rigid_sleeve_slides_in_without_jamming(config):
    run = descend(config, 0.0)
    assert abs(run["final"] - DEPTH) < 0.002  # mm: where it was commanded
    assert run["force"].max() < 1.0  # mN


def test_a_compliant_wrist_lets_the_tilted_sleeve_slide_past_the_jam(config, tilted):
    run = descend(config, TILT, WristConfig(stiffness=2.0e4))
    assert abs(run["final"] - DEPTH) < 0.002
    assert run["force"].max() < 100.0  # against the rigid sleeve's newtons
    assert run["force"].max() < 0.05 * tilted["force"].max()
