"""The left-to-right skill HMM: structure kept by Baum-Welch, generation rules, JSON persistence."""

import numpy as np
import pytest

from tests.helpers import grasp_demos
from workbench.learn.hmm import SkillHMM


def test_fit_keeps_left_to_right_structural_zeros():
    m = SkillHMM(n_states=11, max_jump=2, random_state=0).fit(grasp_demos())
    assert np.all(m.transmat_[~m.band()] == 0)
    assert np.allclose(m.transmat_.sum(axis=1), 1) and np.allclose(m.emissionprob_.sum(axis=1), 1)
    assert np.all(m.startprob_[4:] == 0)  # π starts as 0.4, 0.2, 0.2, 0.2, 0, ...: zeros stay


def test_generation_gives_valid_symbols_and_learns_the_skill():
    demos = grasp_demos()
    m = SkillHMM(n_states=11, random_state=0).fit(demos)
    for seq in (m.generate(11), m.most_likely(11)):
        assert len(seq) == 11 and all(1 <= s <= 12 for s in seq)
        assert seq[:2] == [12, 5]  # every demo starts RobotAdjusting, IO(manipulator)
    assert m.log_likelihood_ > SkillHMM(n_states=11, n_iter=1, random_state=0).fit(demos).log_likelihood_


def test_same_seed_same_model():
    a = SkillHMM(random_state=3).fit(grasp_demos())
    b = SkillHMM(random_state=3).fit(grasp_demos())
    assert np.array_equal(a.transmat_, b.transmat_) and np.array_equal(a.emissionprob_, b.emissionprob_)


def test_stall_rule_leaves_a_state_after_its_expected_dwell():
    m = SkillHMM(n_states=3, n_symbols=3)
    m.startprob_ = np.array([1.0, 0, 0])
    m.transmat_ = np.array([[0.75, 0.25, 0], [0, 0.5, 0.5], [0, 0, 1.0]])  # self-transitions dominate
    m.emissionprob_ = np.eye(3)
    assert m.generate(8) == [1, 1, 1, 1, 2, 2, 3, 3]  # dwell 1/(1-0.75) = 4, then 1/(1-0.5) = 2


def test_save_load_round_trip(tmp_path):
    m = SkillHMM(random_state=1).fit(grasp_demos())
    m.save(tmp_path / "grasp.json")
    back = SkillHMM.load(tmp_path / "grasp.json")
    assert back.generate(11) == m.generate(11) and back.score(grasp_demos()) == pytest.approx(m.score(grasp_demos()))
    (tmp_path / "bad.json").write_text('{"format": "other"}')
    with pytest.raises(ValueError, match=r"format tag 'other' found, 'workbench\.SkillHMM/2' expected"):
        SkillHMM.load(tmp_path / "bad.json")


def test_bad_symbols_are_named():
    with pytest.raises(ValueError, match=r"motion numbers 1..12, got \[0, 13\]"):
        SkillHMM().fit([[1, 0, 13]])


def test_states_no_demonstration_reaches_keep_a_valid_model():
    """Three-step demonstrations, five strictly sequential states: the last two are never reached."""
    seqs = [[1, 5, 1], [1, 5, 1], [12, 5, 1]]
    hmm = SkillHMM(n_states=5, max_jump=1, random_state=0).fit(seqs)
    assert np.allclose(hmm.emissionprob_.sum(axis=1), 1.0)
    assert np.isfinite(hmm.score(seqs)) and hmm.generate(3) == [1, 5, 1]


def test_default_is_the_papers_strict_left_to_right_and_restarts_keep_the_most_likely():
    hmm = SkillHMM(n_states=5)
    i, j = np.indices((5, 5))
    assert np.array_equal(hmm.band(), (j == i) | (j == i + 1))  # a_ij = 0 unless j = i or i + 1
    demos = grasp_demos(seed=2)
    # the first restart is the single run (same seed), so the best of 6 is at least as likely
    one = SkillHMM(n_states=11, n_init=1, n_iter=50, random_state=4).fit(demos)
    six = SkillHMM(n_states=11, n_init=6, n_iter=50, random_state=4).fit(demos)
    assert six.log_likelihood_ >= one.log_likelihood_
    assert np.all(six.transmat_[~six.band()] == 0)
    with pytest.raises(ValueError, match="n_init"):
        SkillHMM(n_init=0).fit(demos)
