"""BLEU of each method's generated sequence per skill (seed 000, VI.B, Fig. 9), and leave-one-part-out.

- ``bleu.table[skill][method]``: the method's sequence, of the skill's generated length (median
  demonstration length), against ALL demonstrations of the skill at once (multi-reference BLEU).
- ``bleu.paper[skill][method]``: the paper's own generated sequence scored the same way, against
  our demonstrations (how close the simulated demonstrations are to the paper's).
- ``leave_one_part_out[skill][part]``: for every part with demonstrations of the skill, the models
  refitted on the other parts' demonstrations only (generated length = their median), scored
  against the held-out part's demonstrations only. A skill shown by one part alone has no split.

Methods: hmm (eq. 8-10 + stall rule), viterbi (SkillHMM.most_likely), gmr, lwr.
"""

from __future__ import annotations

from typing import Iterator

from tqdm import tqdm

from workbench.eval.bleu import bleu
from workbench.eval.bleu import settings as bleu_settings
from workbench.experiments.amp_hmm.paper import GENERATED
from workbench.experiments.amp_hmm.segment import Segment
from workbench.experiments.amp_hmm.skills import (
    demonstrations,
    fit_skill,
    fit_skills,
    generate,
    median_length,
    missing,
    settings,
)

METHODS = ("hmm", "viterbi", "gmr", "lwr")


def scores(generated: dict[str, list[int]], references, eval_cfg) -> dict[str, float]:
    refs = [list(r) for r in references]
    return {method: bleu(seq, refs, order=int(eval_cfg.bleu_order), smoothing=str(eval_cfg.smoothing))
            for method, seq in generated.items()}


def bleu_table(segments: list[Segment], models: dict[str, dict], eval_cfg) -> dict:
    """The ``bleu`` block of evaluation.json for fitted ``models`` (skill -> {method: model})."""
    demos = demonstrations(segments)
    table, generated, lengths, paper = {}, {}, {}, {}
    for skill, by_method in models.items():
        if skill not in demos:
            raise ValueError(f"models of skill {skill!r} given, but the segments hold no demonstration of it")
        refs = [s.motions for s in demos[skill]]
        lengths[skill] = median_length(refs)
        generated[skill] = generate(by_method, lengths[skill])
        table[skill] = scores(generated[skill], refs, eval_cfg)
        paper[skill] = scores({m: list(seqs[skill]) for m, seqs in GENERATED.items() if skill in seqs}, refs, eval_cfg)
    order, smoothing = int(eval_cfg.bleu_order), str(eval_cfg.smoothing)
    return {"settings": bleu_settings(order, smoothing), "order": order, "smoothing": smoothing,
            "table": table, "generated": generated, "demos": {k: len(v) for k, v in demos.items() if k in models},
            "lengths": lengths, "paper": paper}


def splits(segments: list[Segment]) -> Iterator[tuple[str, str, list[Segment], list[Segment]]]:
    """(skill, held-out part, training segments, held-out segments) for every skill and part with
    demonstrations of it, when other parts remain to train on."""
    for skill, segs in demonstrations(segments).items():
        for part in dict.fromkeys(s.part for s in segs):  # parts in order of appearance
            train = [s for s in segs if s.part != part]
            if train:
                yield skill, part, train, [s for s in segs if s.part == part]


def leave_one_part_out(segments: list[Segment], learn_cfg, eval_cfg, seed: int,
                       progress: bool = True) -> tuple[dict, dict]:
    """({skill: {part: {method: BLEU}}}, {skill: {part: {held_out, train, length}}})."""
    todo = list(splits(segments))
    table: dict[str, dict] = {}
    counts: dict[str, dict] = {}
    for skill, part, train, test in tqdm(todo, desc="leave-one-part-out", unit="split", disable=not progress):
        refs = [s.motions for s in train]
        n = median_length(refs)
        generated = generate(fit_skill(skill, refs, learn_cfg, seed), n)
        table.setdefault(skill, {})[part] = scores(generated, [s.motions for s in test], eval_cfg)
        counts.setdefault(skill, {})[part] = {"held_out": len(test), "train": len(train), "length": n}
    return table, counts


def evaluate(segments: list[Segment], learn_cfg, eval_cfg, seed: int, models: dict | None = None,
             progress: bool = True) -> dict:
    """evaluation.json without ``closed_loop``: BLEU table (of ``models``, fitted here when not given),
    generated sequences, leave-one-part-out (when ``evaluate.leave_one_part_out``)."""
    models = fit_skills(segments, learn_cfg, seed) if models is None else models
    out = {"seed": seed, "learn": settings(learn_cfg), "skipped": missing(models),
           "bleu": bleu_table(segments, models, eval_cfg)}
    if eval_cfg.leave_one_part_out:
        out["leave_one_part_out"], out["leave_one_part_out_counts"] = leave_one_part_out(
            segments, learn_cfg, eval_cfg, seed, progress)
    return out
