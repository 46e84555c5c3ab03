"""Seed 001's force constrained actions as the executor steps them (``force_references`` with
``compliant_step``): a needle move-out learned from demonstrations that start on a 50 mN preload,
executed from a 12 mN one against a stiff contact on a 1 µm stage."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.control.stiffness import ForceConstraint, compliant_step, force_constraint_factor
from workbench.experiments.precision.action_models import Action
from workbench.experiments.precision.execution import at_rest, force_references, force_sigma, starts_leaving
from workbench.learn.coupled import CoupledGMR
from workbench.learn.seds import SEDS

LAMBDA, FLOOR, CONTACT = 10.0, 2.0, 10.0  # mN/µm, mN, mN/µm (the needle on the module, in series with the stage)


@pytest.fixture(scope="module")
def move_out() -> Action:
    """7 demonstrated move-outs, 3 mm up (a third of what is left per step, as the teacher): the
    descent's ~50 mN preload at the first sample, none once the needle has lifted."""
    rng = np.random.default_rng(0)
    motions, forces = [], []
    for _ in range(7):
        z = [0.0]
        while 3000.0 - z[-1] > 10.0:  # the teacher's hand: 3 % noise on each step
            z.append(z[-1] + min(1000.0, 0.35 * (3000.0 - z[-1])) * (1 + rng.normal(0, 0.03)))
        m = np.column_stack([rng.normal(0, 0.3, len(z)), rng.normal(0, 0.3, len(z)), z])
        f = rng.normal(0, 0.05, m.shape)
        f[0] = [-11.0, -3.0, 50.0] + rng.normal(0, 1.0, 3)
        motions.append(m)
        forces.append(f)
    target = np.mean([m[-1] for m in motions], axis=0)  # eq. 8
    motions = [m - m[-1] for m in motions]  # eq. 9
    velocities = [np.vstack([np.diff(m, axis=0), np.zeros((1, 3))]) for m in motions]
    action = Action(8, "needle move out", "force_constrained", ["m2"], target=target.tolist())
    action.ds = SEDS(2, objective="mse", random_state=0, max_iter=200).fit(motions, velocities=velocities,
                                                                             target=np.zeros(3))
    action.coupled = CoupledGMR(3, random_state=0).fit(motions, forces, target=np.zeros(3))
    return action


def execute(action, leaving: bool, preload: float = 12.0, steps: int = 200):
    """The executor's loop against a surface at z = 0 (the stage's µm grid): returns the positions
    (µm from the start), the forces (mN) and the steps to the DS's convergence (None: not in ``steps``)."""
    z0 = -preload / CONTACT  # pressed into the surface by the preload
    xi = np.array([0.0, 0.0, 0.0])
    target, method = np.asarray(action.target), ForceConstraint()
    path, felt = [], []
    for t in range(steps):
        f = np.array([0.0, 0.0, CONTACT * max(0.0, -(z0 + xi[2]))])
        path.append(xi.copy())
        felt.append(f)
        x = xi - target
        x_next, gamma, f_ref, _ = force_references(action, method, x, f, FLOOR, leaving)
        if np.linalg.norm(x_next - x) < 1.0:
            return np.array(path), np.array(felt), t
        xi = np.round(compliant_step(xi, x_next + target, f, f_ref, gamma, LAMBDA))  # the stage's 1 µm
    return np.array(path), np.array(felt), None


def test_the_learned_move_out_starts_on_the_demonstrated_preload(move_out):
    f0, cov = move_out.coupled.infer(-np.asarray(move_out.target), return_cov=True)  # at the start
    assert f0[2] == pytest.approx(50.0, abs=3.0)  # what eq. 14 would compare a 12 mN start with
    assert force_constraint_factor(12.0 - f0[2], force_sigma(cov, FLOOR)[2]) < 0.01
    assert starts_leaving(move_out, FLOOR)  # the executor's judgement, from the learned models alone


def test_a_move_out_held_at_a_smaller_preload_is_released(move_out):
    path, felt, done = execute(move_out, leaving=True)
    assert felt[0][2] == pytest.approx(12.0)
    assert felt[1][2] == 0.0 and path[1][2] > 100.0  # off the surface at the first step, with the DS
    assert done is not None and done < 40
    assert path[-1][2] == pytest.approx(move_out.target[2], abs=15.0)


def test_pressing_for_the_demonstrated_preload_holds_the_needle(move_out):
    """Without the rule (eq. 13 and 14 on the inference as it is): 200 steps on the module, Γ ≈ 0
    and eq. 13's force term pressing down, as the executions before it measured."""
    path, felt, done = execute(move_out, leaving=False)
    assert done is None
    assert np.abs(path[:, 2]).max() <= 5.0 and felt[-1][2] > 0.0


def test_a_descent_dithering_by_one_count_against_a_contact_is_at_rest():
    """The stall measured on the oblique cell (execution 0's compliant insertion, README "The oblique
    mid view"): the sleeve on the chamfer, a contact of 1.69 mN/µm, f_r = 0 with σ_f at its floor
    and the DS's next state 93 µm below. Eq. 13's force term gives way by under a count and the
    DS step, through eq. 14's small Γ, pushes back by over one: the 1 µm stage alternates between
    two counts for ever, and no single step is a move below ε. at_rest takes it as rest once its
    window holds the two counts; a creep of a count per step is not rest."""
    k, surface = 1.69, 4.6  # mN/µm, µm: 7.8 mN at z = 0, 9.5 mN at z = -1 (as measured)
    z, readings, rested = 0.0, [], []
    for _ in range(20):
        readings.append(np.array([0.0, 0.0, z]))
        rested.append((at_rest(readings, 1.0, 1.0, 0), at_rest(readings, 1.0, 1.0, 4)))
        f = np.array([0.0, 0.0, k * max(0.0, surface - z)])
        gamma = force_constraint_factor(f, FLOOR)
        z = float(np.round(compliant_step([0, 0, z], [0, 0, z - 93.0], f, np.zeros(3), gamma, LAMBDA))[2])
    assert sorted({r[2] for r in readings}) == [-1.0, 0.0]
    assert np.all(np.abs(np.diff([r[2] for r in readings])) == 1.0)  # a count every step
    assert not any(single for single, _ in rested)  # the one-step test alone: a 200-step stall
    assert [windowed for _, windowed in rested][:5] == [False, False, False, True, True]
    creep = [np.array([0.0, 0.0, -float(t)]) for t in range(10)]
    assert not any(at_rest(creep[:n], 1.0, 1.0, 4) for n in range(1, 11))
    assert at_rest([np.zeros(3), np.zeros(3)], 1.0, 1.0, 4)  # no move: at rest at once, as before


def test_a_descent_cycling_around_three_counts_is_at_rest():
    """The stall measured over seed 1's demonstrations (execution 4's compliant insertion, 200 steps,
    README "Measured"): the 1 µm stage settling onto the chamfer, then cycling through -4103,
    -4102, -4101 µm against 7.7-11.2 mN for ever, two counts wide. at_rest takes it as rest when the
    cycle first comes back (the 4th reading of it); not the settling before it, a count or two a step."""
    z = [-4109, -4107, -4105, -4104, -4103, -4102, -4101, -4103, -4102, -4101, -4103, -4102]  # µm, steps 20-31
    readings = [np.array([-16.0, 14.0, float(v)]) for v in z]
    rested = [at_rest(readings[:n], 1.0, 1.0, 4) for n in range(1, len(z) + 1)]
    assert rested.index(True) == 7 and all(rested[7:])  # step 27: back on -4103 of step 24
    assert not any(at_rest(readings[:n], 1.0, 1.0, 0) for n in range(1, len(z) + 1))  # no step < ε
