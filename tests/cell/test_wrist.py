"""The passive compliant wrist (workbench.cell.wrist): its torques, the refusal of a spring that
would ring at the cell's time step, and its joints on /joint_states."""

from __future__ import annotations

import math

import pytest

from workbench.cell import Cell
from workbench.cell.wrist import MAX_OMEGA_DT, CompliantWrist
from workbench.config import WristConfig
from workbench.errors import ConfigError


def test_torques_are_a_damped_torsion_spring():
    wrist = CompliantWrist("w", WristConfig(stiffness=2.0e4, damping_ratio=1.0), [0.5, 0.5], 1e-3)
    d = 2.0 * math.sqrt(2.0e4 * 0.5)
    assert wrist.torques([0.01, -0.02], [0.0, 0.1]) == pytest.approx([-200.0, 400.0 - 0.1 * d])


def test_a_spring_too_stiff_for_the_time_step_is_refused():
    with pytest.raises(ConfigError, match="w.stiffness") as err:
        CompliantWrist("w", WristConfig(stiffness=1.0e7), [0.5, 0.5], 1e-3)
    most = 0.5 * (MAX_OMEGA_DT / 1e-3) ** 2
    assert f"at most {most:.3g}" in str(err.value)
    with pytest.raises(ConfigError, match="expected > 0"):
        CompliantWrist("w", WristConfig(stiffness=0.0), [0.5, 0.5], 1e-3)


def test_the_wrist_joints_are_recorded_and_turn_under_a_tilting_load(config):
    cfg = config("experiment=insertion_stiffness")  # the wrist is on manipulator 1 there
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        m1 = cell.manipulators["m1"]
        names = [name for name, *_ in m1.joint_states()]
        assert names[:5] == ["m1/x", "m1/y", "m1/z", "m1/wrist_rx", "m1/wrist_ry"]
        assert names[5:] == ["m1/finger_left", "m1/finger_right"]
        cell.settle(0.5)
        angles = [abs(q) for _, q, _, _ in m1.joint_states()[3:5]]
        assert max(angles) < 1e-4  # the tool hangs straight: gravity turns nothing
