"""Seed 001's compliant motion controller (eq. 13) and its stiffness modulation (eq. 14, the
stiffness profile, constant); the contact physics the insertion study stands on: tests/cell/test_jam.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from workbench.control.stiffness import (ConstantStiffness, ForceConstraint, StiffnessProfile, compliant_step,
                                         fit_profile, force_constraint_factor, leaves_contact, modulation,
                                         profile_factors, released_preload, window_variance)


def test_eq14_high_inside_the_band_low_beyond_three_sigma():
    sigma = np.array([10.0, 10.0, 10.0])
    g = force_constraint_factor(np.array([0.0, 10.0, -30.0]), sigma)
    assert g[0] == pytest.approx(1 - 1 / (1 + math.exp(4)))  # 0.982
    assert g[1] == pytest.approx(1 - 1 / (1 + math.exp(2)))  # 0.881 at |e| = σ
    assert g[2] == pytest.approx(1 - 1 / (1 + math.exp(-2)))  # 0.119 at 3σ, either sign
    assert force_constraint_factor(np.array([20.0]), np.array([10.0]))[0] == pytest.approx(0.5)
    e = np.linspace(0, 60, 61)
    assert np.all(np.diff(force_constraint_factor(e, np.full_like(e, 10.0))) < 0)  # decreasing in |e|
    assert ForceConstraint().factor(None, [5.0, 0, 0], [0.0, 0, 0], sigma)[0] == pytest.approx(
        force_constraint_factor(np.array([5.0]), np.array([10.0]))[0])
    assert np.all(ConstantStiffness().factor(None, [99.0, 0, 0], [0.0, 0, 0], sigma) == 1.0)


def test_eq13_against_a_hand_computed_step():
    # x: 0 + 0.5·(2 - 0) + (30 - 0)/10 = 4; y: nothing asked, nothing felt: stays;
    # z: -100 + 0.25·(-180 + 100) + (5 - 10)/10 = -120.5
    out = compliant_step([0.0, 0.0, -100.0], [2.0, 0.0, -180.0], [30.0, 0.0, 5.0], [0.0, 0.0, 10.0],
                         [0.5, 1.0, 0.25], 10.0)
    assert out == pytest.approx([4.0, 0.0, -120.5])
    # Γ = 0: pure force control, the step gives way by (f - f_r)/k whatever the DS asks
    assert compliant_step([0.0] * 3, [5.0] * 3, [20.0, 0, 0], [0.0] * 3, [0.0] * 3, 10.0) == pytest.approx([2.0, 0, 0])
    # Γ = I (constant stiffness): the DS reference, yielding 1 µm per 10 mN of force error (Λ acts)
    assert compliant_step([0.0] * 3, [5.0] * 3, [20.0, 0, 0], [0.0] * 3, [1.0] * 3, 10.0) == pytest.approx([7.0, 5, 5])


def test_a_move_out_leaves_its_contact_an_insertion_or_a_descent_does_not():
    up, down, floor = np.array([0.0, 0.0, 900.0]), np.array([0.0, 0.0, -20.0]), 2.0
    preload = np.array([-11.0, -3.0, 50.0])  # a move-out's start: the descent's preload (contact pushes up)
    assert leaves_contact(up, preload, floor)
    assert not leaves_contact(down, preload, floor)  # pressing into it: a descent ending on the module
    assert not leaves_contact(down, [0.0, 0.0, 0.0], floor)  # free air: an insertion's start
    assert not leaves_contact(up, [0.0, 0.0, 1.5], floor)  # below the least force that counts as contact


def test_released_preload_presses_for_no_more_than_is_left():
    preload = np.array([-11.0, -3.0, 50.0])
    # what is left of the preload is desired, no more
    assert released_preload(preload, [-2.0, 0.0, 12.0]) == pytest.approx([-2.0, 0.0, 12.0])
    # pushed harder than demonstrated, or from the other side: still a force error (the learned value, or 0)
    assert released_preload(preload, [-15.0, 1.0, 80.0]) == pytest.approx([-11.0, 0.0, 50.0])
    assert released_preload([0.0, 0.0, 0.0], [0.0, 0.0, 7.0]) == pytest.approx([0.0, 0.0, 0.0])
    # eq. 14 then has no error to drop Γ for at a smaller preload
    e = np.asarray([0.0, 0.0, 12.0]) - released_preload(preload, [0.0, 0.0, 12.0])
    assert force_constraint_factor(e, np.full(3, 2.0)) == pytest.approx(np.full(3, 1 - 1 / (1 + math.exp(4))))


def test_stiffness_profile_criterion():
    demos = np.array([[[0.0], [0.0], [3.0], [0.0], [0.0]], [[0.0], [0.0], [1.0], [0.0], [0.0]]])
    assert window_variance(demos, 5)[2, 0] == pytest.approx(np.var([3.0, 1.0]) / 5)  # one of 5 steps differs
    assert window_variance(demos, 5)[0, 0] == pytest.approx(np.var([3.0, 1.0]) / 3)  # clipped window
    t = np.arange(40.0)
    # two demonstrations: the same motion (z steadily down, x from two starts converging), the
    # force agreeing before contact (t < 20) and disagreeing in it
    motions = [np.c_[(1 - t / 39) * a, t * 0, -10 * (39 - t)] for a in (-5.0, 5.0)]
    forces = [np.c_[t * 0, t * 0, np.where(t > 20, b * (t - 20), 0.0)] for b in (1.0, 3.0)]
    g = profile_factors(motions, forces)
    assert len(g) == 2 and g[0].shape == (40, 3) and np.all((g[0] >= 0) & (g[0] <= 1))
    assert g[0][35, 2] > 0.5  # in contact the demos agree on z, not on fz: stiff
    assert g[0][2, 0] < 0.5  # x starts apart while fx agrees (zero): compliant
    assert g[0][35, 0] > g[0][2, 0]  # and stiffens as the starts converge


def test_stiffness_profile_estimator_is_the_modulation():
    t = np.arange(40.0)
    motions = [np.c_[(1 - t / 39) * a, t * 0, -10 * (39 - t)] for a in (-5.0, 5.0)]
    forces = [np.c_[t * 0, t * 0, np.where(t > 20, b * (t - 20), 0.0)] for b in (1.0, 3.0)]
    profile = fit_profile(motions, forces, 2, 0)
    assert isinstance(profile, StiffnessProfile) and profile.get_params()["n_components"] == 2
    same = StiffnessProfile(n_components=2, random_state=0).fit(motions, forces)
    np.testing.assert_array_equal(profile.predict([0.0, 100.0]), same.predict([0.0, 100.0]))

    class Learned:
        name = "insert"
    Learned.profile = profile
    assert modulation("stiffness_profile", Learned) is profile
    g = profile.factor(motions[0][35], None, None, None)
    assert g.shape == (3,) and np.all((g >= 0) & (g <= 1))
    with pytest.raises(ValueError, match=r"forces\[1\]: shape \(39, 3\), expected \(40, 3\)"):
        StiffnessProfile().fit(motions, [forces[0], forces[1][1:]])


def test_modulation_names(config):
    class Learned:
        name, profile = "insert", None
    assert modulation("proposed", Learned).name == "proposed"
    with pytest.raises(ValueError, match="no learned stiffness profile"):
        modulation("stiffness_profile", Learned)
    with pytest.raises(ValueError, match="expected one of proposed, stiffness_profile, constant"):
        modulation("impedance", Learned)
