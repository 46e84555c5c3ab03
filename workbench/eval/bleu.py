"""BLEU of a generated motion sequence against demonstrations (seed 000, eq. 11), by sacrebleu.

Motion numbers are the tokens (no tokenizer). The n-gram order and the smoothing are fixed per
call and printed in reports (``settings``): unsmoothed 4-gram BLEU is 0 whenever no 4-gram matches,
which is common on sequences of 5-13 symbols.

**Adaptive order** (``order="adaptive"``, seed 000's short skills): the n-gram order is
``min(max_order, len(hypothesis))``, so a hypothesis shorter than ``max_order`` is scored on the
n-grams it can have (``[11, 7, 3]`` against itself: 1.0, where order 4 gives 0). Reports give it
beside the fixed order.

No logging side effects: the score is sacrebleu's ``corpus_score`` of the one hypothesis, which
computes exactly what ``sentence_score`` does but without its warning about ``effective_order``
(the order is fixed on purpose), so no logger's level needs changing.
"""

from __future__ import annotations

from sacrebleu.metrics import BLEU

SMOOTHING = ("none", "floor", "add-k", "exp")
MAX_ORDER = 4


def adaptive_order(hypothesis, max_order: int = MAX_ORDER) -> int:
    """The n-gram order for ``hypothesis`` under the adaptive rule: min(max_order, its length), at least 1."""
    return max(1, min(int(max_order), len(hypothesis)))


def bleu(hypothesis: list[int], references: list[list[int]], order: int | str = MAX_ORDER,
         smoothing: str = "exp", max_order: int = MAX_ORDER) -> float:
    """Sentence BLEU in [0, 1] of one sequence against every reference sequence at once; ``order``
    an int, or "adaptive" for ``adaptive_order(hypothesis, max_order)``."""
    if order == "adaptive":
        order = adaptive_order(hypothesis, max_order)
    elif isinstance(order, str) or int(order) < 1:
        raise ValueError(f"order: expected a positive n-gram order or 'adaptive', got {order!r}")
    if smoothing not in SMOOTHING:
        raise ValueError(f"smoothing: expected one of {', '.join(SMOOTHING)}, got {smoothing!r}")
    if not references:
        raise ValueError("references: expected at least one demonstration")
    # a fixed order, stated in reports (sacrebleu's effective_order would lower it on short inputs)
    metric = BLEU(max_ngram_order=order, smooth_method=smoothing, tokenize="none", effective_order=False)
    words = lambda seq: " ".join(str(int(s)) for s in seq)  # noqa: E731
    # sentence BLEU: one hypothesis, every reference its own one-line reference stream
    score = metric.corpus_score([words(hypothesis)], [[words(r)] for r in references]).score / 100.0
    return min(1.0, score)  # a perfect match comes back as 100.00000000000004 %


def settings(order: int = MAX_ORDER, smoothing: str = "exp") -> str:
    return (f"sacrebleu sentence BLEU, tokens = motion numbers, max n-gram order {order} (adaptive: "
            f"min({order}, hypothesis length)), smoothing {smoothing!r}")
