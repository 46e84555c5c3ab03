"""Per-skill models from segments: fit (structure, skips, filters), generated lengths, save / load,
settings errors."""

import numpy as np
import pytest

from tests.helpers import amp_segments
from workbench.experiments.amp_hmm.config import AmpLearnConfig as LearnConfig
from workbench.experiments.amp_hmm.segment import Segment
from workbench.experiments.amp_hmm.skills import (describe, fit_skills, generate, hmm_sequence, load_lengths,
                                                  load_models, median_length, missing, save_models, skill_lengths)

LEARN = LearnConfig(n_states=6, n_iter=30, n_init=2)


def test_fit_skills_keeps_structure_skips_and_filters():
    segs = amp_segments()
    # a failed segment of grasp with a motion no successful one has (9): not a demonstration
    segs.append(Segment(99, "p1", "grasp", (12, 9, 9, 9), 0.0, 1.0, "x.mcap", "failed"))
    models = fit_skills(segs, LEARN, seed=0)
    assert list(models) == ["grasp", "handover", "alignment", "insert1", "insert2"]
    assert not missing(models)
    for skill, by_method in models.items():
        hmm = by_method["hmm"]
        assert np.all(hmm.transmat_[~hmm.band()] == 0), skill  # left-to-right zeros kept
        assert np.all(hmm.startprob_[4:] == 0), skill
        longest = max(len(s.motions) for s in segs if s.skill == skill and s.outcome == "ok")
        assert hmm.n_states == min(LEARN.n_states, longest)
        assert by_method["gmr"].n_components_ <= LEARN.gmr_components[skill]
    assert models["grasp"]["hmm"].emissionprob_[:, 9 - 1].max() == 0  # the failed segment was left out
    models = fit_skills([s for s in segs if s.skill == "grasp"], LEARN, seed=0)
    assert list(models) == ["grasp"] and missing(models) == ["handover", "alignment", "insert1", "insert2"]


def test_generated_length_is_the_median_demonstration_length():
    segs = amp_segments()
    lengths = skill_lengths(segs)
    for skill, n in lengths.items():
        assert n == median_length([s.motions for s in segs if s.skill == skill])
    assert median_length([(1,) * 4, (1,) * 5]) == 5 and median_length([(1,) * 4, (1,) * 5, (1,) * 9]) == 5


def test_save_load_round_trip(tmp_path):
    segs = amp_segments()
    models = fit_skills(segs, LEARN, seed=3)
    save_models(models, tmp_path, describe(segs), seed=3)
    back = load_models(tmp_path)
    lengths = load_lengths(tmp_path)
    assert lengths == skill_lengths(segs)
    for skill in models:
        assert generate(back[skill], lengths[skill]) == generate(models[skill], lengths[skill])
        assert np.array_equal(back[skill]["hmm"].transmat_, models[skill]["hmm"].transmat_)
    # a later fit without some skills removes their stale model files
    only_grasp = {"grasp": models["grasp"]}
    save_models(only_grasp, tmp_path, describe(segs), seed=3)
    assert list(load_models(tmp_path)) == ["grasp"] and not (tmp_path / "insert2" / "hmm.json").exists()
    with pytest.raises(FileNotFoundError, match="workbench learn"):
        load_models(tmp_path / "nowhere")


def test_settings_errors_name_the_key():
    segs = [s for s in amp_segments() if s.skill == "grasp"]
    with pytest.raises(ValueError, match="learn.gmr_components.grasp"):
        fit_skills(segs, LearnConfig(gmr_components={"insert1": 3}), seed=0)
    hmm = fit_skills(segs, LEARN, seed=0)["grasp"]["hmm"]
    assert hmm_sequence(hmm, 5, "viterbi") == hmm.most_likely(5) and hmm_sequence(hmm, 5) == hmm.generate(5)
    with pytest.raises(ValueError, match="learn.generate: expected greedy or viterbi"):
        hmm_sequence(hmm, 5, "beam")
