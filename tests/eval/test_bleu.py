"""BLEU (sacrebleu, fixed order and smoothing): by hand, and without logging."""

import logging
import math

import pytest

from workbench.eval.bleu import bleu, settings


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
