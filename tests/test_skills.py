"""Per-skill models from segments (fit, save/load) and their evaluation (BLEU table, leave one part out)."""

import numpy as np
import pytest

from workbench.amp.paper import GENERATED
from workbench.amp.segment import Segment
from workbench.config import EvaluateConfig, LearnConfig
from workbench.eval.amp import evaluate, leave_one_part_out, splits
from workbench.eval.bleu import bleu
from workbench.learn.skills import (describe, fit_skill, fit_skills, generate, hmm_sequence, load_lengths,
                                    load_models, median_length, missing, save_models, skill_lengths)

LEARN = LearnConfig(n_states=6, n_iter=30)
EVAL = EvaluateConfig(bleu_order=4, smoothing="exp")
# which skills each part's assembly has (as the paper's parts 1-3, 4 and 11-13)
PART_SKILLS = {"p1": ("grasp", "handover", "alignment", "insert1"), "p2": ("grasp", "handover", "insert2"),
               "p3": ("grasp", "alignment", "insert1")}


def _variant(base, rng) -> tuple[int, ...]:
    """The paper's sequence with seeded demonstrator variation: a swap, a repeat, or as is."""
    s = list(base)
    r = rng.random()
    if r < 0.35:
        i = int(rng.integers(1, len(s) - 1))
        s[i], s[i + 1] = s[i + 1], s[i]
    elif r < 0.6:
        i = int(rng.integers(1, len(s)))
        s.insert(i, s[i - 1])
    return tuple(s)


def amp_segments(seed: int = 0, demos_per_part: int = 2) -> list[Segment]:
    """Segments of ``demos_per_part`` demos of every part of PART_SKILLS, as a run would hold them."""
    rng = np.random.default_rng(seed)
    out, demo = [], 0
    for part, skills in PART_SKILLS.items():
        for _ in range(demos_per_part):
            t = 0.0
            for skill in skills:
                motions = _variant(GENERATED["hmm"][skill], rng)
                out.append(Segment(demo, part, skill, motions, t, t + len(motions), f"demo_{demo:03d}.mcap", "ok"))
                t += len(motions)
            demo += 1
    return out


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


def test_bleu_table_is_sacrebleu_against_all_demonstrations():
    segs = amp_segments()
    ev = evaluate(segs, LEARN, EVAL, seed=0, progress=False)
    models = fit_skills(segs, LEARN, seed=0)  # same seed: the same models
    b = ev["bleu"]
    assert b["order"] == 4 and b["smoothing"] == "exp" and "order 4" in b["settings"]
    for skill, row in b["table"].items():
        refs = [list(s.motions) for s in segs if s.skill == skill]
        n = median_length(refs)
        assert b["lengths"][skill] == n and b["demos"][skill] == len(refs)
        gen = generate(models[skill], n)
        assert b["generated"][skill] == gen and set(row) == {"hmm", "viterbi", "gmr", "lwr"}
        for method, value in row.items():
            assert value == bleu(gen[method], refs, order=4, smoothing="exp"), (skill, method)
        assert b["paper"][skill]["hmm"] == bleu(list(GENERATED["hmm"][skill]), refs, order=4, smoothing="exp")
    assert b["table"]["grasp"]["hmm"] > 0.5  # variations of one sequence: the HMM recovers it


def test_leave_one_part_out_excludes_the_held_out_part():
    segs = amp_segments()
    # part p4 shows grasp with motions no other part uses (9, 10)
    p4 = [Segment(50 + i, "p4", "grasp", (9, 10, 9, 10, 9), 0.0, 5.0, "p4.mcap", "ok") for i in range(2)]
    segs += p4
    seen = set()
    for skill, part, train, test in splits(segs):
        assert all(s.part != part for s in train) and all(s.part == part and s.skill == skill for s in test)
        assert len(train) + len(test) == sum(s.skill == skill for s in segs)
        seen.add((skill, part))
    assert ("grasp", "p4") in seen and not any(skill == "insert2" for skill, _ in seen)  # one part: no split
    table, counts = leave_one_part_out(segs, LEARN, EVAL, seed=0, progress=False)
    assert counts["grasp"]["p4"] == {"held_out": 2, "train": 6, "length": median_length([s.motions for s in segs
                                                                                         if s.part != "p4" and
                                                                                         s.skill == "grasp"])}
    # the held-out score is that of models refitted without p4, scored against p4 only
    train = [s.motions for s in segs if s.skill == "grasp" and s.part != "p4"]
    models = fit_skill("grasp", train, LEARN, 0)
    gen = generate(models, median_length(train))
    assert table["grasp"]["p4"] == {m: bleu(g, [list(s.motions) for s in p4]) for m, g in gen.items()}
    assert models["hmm"].emissionprob_[:, [8, 9]].max() == 0  # p4's motions never reached its HMM
    assert table["grasp"]["p4"]["hmm"] == 0.0 and table["grasp"]["p4"]["viterbi"] == 0.0
    assert "insert2" not in table


def test_settings_errors_name_the_key():
    segs = [s for s in amp_segments() if s.skill == "grasp"]
    with pytest.raises(ValueError, match="learn.gmr_components.grasp"):
        fit_skills(segs, LearnConfig(gmr_components={"insert1": 3}), seed=0)
    hmm = fit_skills(segs, LEARN, seed=0)["grasp"]["hmm"]
    assert hmm_sequence(hmm, 5, "viterbi") == hmm.most_likely(5) and hmm_sequence(hmm, 5) == hmm.generate(5)
    with pytest.raises(ValueError, match="learn.generate: expected greedy or viterbi"):
        hmm_sequence(hmm, 5, "beam")
