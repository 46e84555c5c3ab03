"""BLEU (sacrebleu, fixed order and smoothing) and the GMR / LWR sequence baselines."""

import math

import numpy as np
import pytest

from workbench.eval.bleu import bleu, settings
from workbench.learn.baselines import GMRSequence, LWRSequence
from workbench.learn.hmm import SkillHMM

from .test_hmm import _demos


def test_bleu_by_hand():
    # unigram precision 3/4, bigram 2/3, equal lengths (BP = 1): BLEU-2 = sqrt(3/4 * 2/3)
    assert bleu([1, 2, 3, 4], [[1, 2, 3, 5]], order=2, smoothing="none") == pytest.approx(math.sqrt(0.5))
    assert bleu([1, 2, 3, 4, 5], [[1, 2, 3, 4, 5]]) == pytest.approx(1.0)
    # counts clipped by the most a reference holds (two 7s); closest reference length 2 (ties go
    # to the shorter), so no brevity penalty: BLEU-1 = 2/3
    assert bleu([7, 7, 7], [[7, 1, 2, 3], [7, 7]], order=1, smoothing="none") == pytest.approx(2 / 3)
    # shorter than every reference: brevity penalty exp(1 - 4/3)
    assert bleu([1, 2, 3], [[1, 2, 3, 4]], order=1, smoothing="none") == pytest.approx(math.exp(1 - 4 / 3))
    assert bleu([1, 2], [[3, 4, 5, 6]], order=4, smoothing="none") == 0.0
    assert "order 4" in settings() and "'exp'" in settings()
    with pytest.raises(ValueError, match="smoothing"):
        bleu([1], [[1]], smoothing="magic")


def test_methods_rank_as_in_the_paper_on_structured_demos():
    demos = _demos()
    scores = {type(m).__name__: bleu(m.fit(demos).generate(11), demos)
              for m in (SkillHMM(random_state=0), GMRSequence(35, random_state=0), LWRSequence(1.0))}
    assert scores["SkillHMM"] > max(scores["GMRSequence"], scores["LWRSequence"])


@pytest.mark.parametrize("model", [GMRSequence(13, random_state=0), LWRSequence(0.8)])
def test_baselines_generate_valid_symbols_and_round_trip(model, tmp_path):
    demos = _demos()
    seq = model.fit(demos).generate(12)
    assert len(seq) == 12 and all(1 <= s <= 12 for s in seq) and seq[0] == 12
    model.save(tmp_path / "m.json")
    assert type(model).load(tmp_path / "m.json").generate(12) == seq


def test_gmr_components_are_capped_by_the_data():
    m = GMRSequence(35, random_state=0).fit([[1, 2, 3], [1, 2, 3]])
    assert m.n_components_ == 3
    assert np.allclose(m.predict([0, 1, 2]), [1, 2, 3], atol=0.05)
