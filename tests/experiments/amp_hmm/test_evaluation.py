"""Seed 000's evaluation of the per-skill models: the BLEU table (sacrebleu against all
demonstrations) and leave one part out."""

import numpy as np

from tests.helpers import amp_segments
from workbench.eval.bleu import bleu
from workbench.experiments.amp_hmm.config import AmpEvaluateConfig as EvaluateConfig
from workbench.experiments.amp_hmm.config import AmpLearnConfig as LearnConfig
from workbench.experiments.amp_hmm.evaluation import evaluate, leave_one_part_out, splits
from workbench.experiments.amp_hmm.paper import GENERATED
from workbench.experiments.amp_hmm.segment import Segment
from workbench.experiments.amp_hmm.skills import fit_skill, fit_skills, generate, median_length

LEARN = LearnConfig(n_iter=30, n_init=2)  # the default HMM: strictly left to right, a state per median step
EVAL = EvaluateConfig(bleu_order=4, smoothing="exp", variants={"max_jump=2": {"max_jump": 2}})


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
            assert b["adaptive"][skill][method] == bleu(gen[method], refs, order="adaptive"), (skill, method)
        assert b["paper"][skill]["hmm"] == bleu(list(GENERATED["hmm"][skill]), refs, order=4, smoothing="exp")
        assert b["paper_adaptive"][skill]["hmm"] == bleu(list(GENERATED["hmm"][skill]), refs, order="adaptive")
        assert b["distinct"][skill] == len({tuple(r) for r in refs})
        variant = ev["variants"]["max_jump=2"][skill]  # the named option, refitted beside the default
        assert set(variant) >= {"hmm", "viterbi", "hmm_adaptive", "viterbi_adaptive", "n_states", "generated"}
    assert b["table"]["grasp"]["hmm"] > 0.5  # variations of one sequence: the HMM recovers it
    assert all(ev["leave_one_part_out_adaptive"][k].keys() == ev["leave_one_part_out"][k].keys()
               for k in ev["leave_one_part_out"])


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
    table, adaptive, counts = leave_one_part_out(segs, LEARN, EVAL, seed=0, progress=False)
    assert counts["grasp"]["p4"] == {"held_out": 2, "train": 6, "length": median_length([s.motions for s in segs
                                                                                         if s.part != "p4" and
                                                                                         s.skill == "grasp"])}
    # the held-out score is that of models refitted without p4, scored against p4 only
    train = [s.motions for s in segs if s.skill == "grasp" and s.part != "p4"]
    models = fit_skill("grasp", train, LEARN, 0)
    gen = generate(models, median_length(train))
    assert table["grasp"]["p4"] == {m: bleu(g, [list(s.motions) for s in p4]) for m, g in gen.items()}
    assert adaptive["grasp"]["p4"] == {m: bleu(g, [list(s.motions) for s in p4], order="adaptive")
                                       for m, g in gen.items()}
    B = models["hmm"].emissionprob_
    trained = ~np.all(np.isclose(B, 1 / B.shape[1]), axis=1)  # (unreached states keep a uniform row)
    assert trained.any() and B[trained][:, [8, 9]].max() == 0  # p4's motions never reached its HMM
    assert table["grasp"]["p4"]["hmm"] == 0.0 and table["grasp"]["p4"]["viterbi"] == 0.0
    assert "insert2" not in table
