"""BLEU (sacrebleu, fixed order and smoothing): by hand, and without logging."""

import logging
import math

import pytest

from workbench.eval.bleu import adaptive_order, bleu, settings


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


def test_bleu_logs_nothing(caplog):
    with caplog.at_level(logging.DEBUG):
        bleu([1, 2], [[1, 2, 3]], order=4, smoothing="none")
    assert not [r for r in caplog.records if r.name.startswith("sacrebleu")]


def test_adaptive_order_scores_a_short_sequence_on_the_ngrams_it_can_have():
    assert bleu([11, 7, 3], [[11, 7, 3]], smoothing="none") == 0.0  # order 4: no 4-gram in 3 motions
    assert bleu([11, 7, 3], [[11, 7, 3]], order="adaptive") == pytest.approx(1.0)
    assert bleu([11], [[11]], order="adaptive") == pytest.approx(1.0)
    assert adaptive_order([11, 7, 3]) == 3 and adaptive_order(list(range(9))) == 4 and adaptive_order([]) == 1
    # at the full order both rules agree
    seq, refs = [1, 2, 3, 4, 5, 6], [[1, 2, 3, 4, 6, 5], [1, 3, 2, 4, 5, 6]]
    assert bleu(seq, refs, order="adaptive") == bleu(seq, refs, order=4)
    # by hand, BLEU-3 of [11, 7, 3] against [11, 7, 5]: unigrams 2/3, bigrams 1/2, trigrams 0/1
    assert bleu([11, 7, 3], [[11, 7, 5]], order="adaptive", smoothing="none") == 0.0
    assert bleu([11, 7, 3], [[11, 7, 5]], order="adaptive", smoothing="floor") > 0.0
    assert bleu([11, 7, 3, 3], [[11, 7, 3, 5]], order=3, smoothing="none") == pytest.approx((3 / 4 * 2 / 3 * 1 / 2) ** (1 / 3))
    with pytest.raises(ValueError, match="order"):
        bleu([1], [[1]], order="best")
