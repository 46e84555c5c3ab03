"""BLEU of each method's generated sequence per skill (seed 000, VI.B, Fig. 9), and leave-one-part-out.

- ``bleu.table[skill][method]``: the method's sequence, of the skill's generated length (median
  demonstration length), against ALL demonstrations of the skill at once (multi-reference BLEU),
  n-gram order ``evaluate.bleu_order``; ``bleu.adaptive``: the same with the adaptive order
  (``workbench.eval.bleu.adaptive_order``: min(order, sequence length)).
- ``bleu.distinct[skill]``: how many distinct motion sequences its demonstrations have.
- ``bleu.paper[skill][method]``: the paper's own generated sequence scored the same way, against
  our demonstrations (how close the simulated demonstrations are to the paper's).
- ``leave_one_part_out[skill][part]``: for every part with demonstrations of the skill, the models
  refitted on the other parts' demonstrations only (generated length = their median), scored
  against the held-out part's demonstrations only (``leave_one_part_out_adaptive``: adaptive
  order). A skill shown by one part alone has no split.

Methods: hmm (eq. 8-10 + stall rule), viterbi (SkillHMM.most_likely), gmr, lwr.
"""

from __future__ import annotations

from typing import Iterator

from omegaconf import OmegaConf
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
    hmm_sequences,
    make_models,
    median_length,
    missing,
    settings,
)

METHODS = ("hmm", "viterbi", "gmr", "lwr")


def scores(generated: dict[str, list[int]], references, eval_cfg, adaptive: bool = False) -> dict[str, float]:
    refs = [list(r) for r in references]
    order = "adaptive" if adaptive else int(eval_cfg.bleu_order)
    return {method: bleu(seq, refs, order=order, smoothing=str(eval_cfg.smoothing), max_order=int(eval_cfg.bleu_order))
            for method, seq in generated.items()}


def both(generated: dict[str, list[int]], references, eval_cfg) -> tuple[dict[str, float], dict[str, float]]:
    """(fixed-order scores, adaptive-order scores) per method."""
    return scores(generated, references, eval_cfg), scores(generated, references, eval_cfg, adaptive=True)


def bleu_table(segments: list[Segment], models: dict[str, dict], eval_cfg) -> dict:
    """The ``bleu`` block of evaluation.json for fitted ``models`` (skill -> {method: model})."""
    demos = demonstrations(segments)
    table, adaptive, generated, lengths, paper, paper_adaptive = {}, {}, {}, {}, {}, {}
    for skill, by_method in models.items():
        if skill not in demos:
            raise ValueError(f"models of skill {skill!r} given, but the segments hold no demonstration of it")
        refs = [s.motions for s in demos[skill]]
        lengths[skill] = median_length(refs)
        generated[skill] = generate(by_method, lengths[skill])
        table[skill], adaptive[skill] = both(generated[skill], refs, eval_cfg)
        theirs = {m: list(seqs[skill]) for m, seqs in GENERATED.items() if skill in seqs}
        paper[skill], paper_adaptive[skill] = both(theirs, refs, eval_cfg)
    order, smoothing = int(eval_cfg.bleu_order), str(eval_cfg.smoothing)
    return {"settings": bleu_settings(order, smoothing), "order": order, "smoothing": smoothing,
            "table": table, "adaptive": adaptive, "generated": generated,
            "demos": {k: len(v) for k, v in demos.items() if k in models},
            "distinct": {k: len({s.motions for s in v}) for k, v in demos.items() if k in models},
            "lengths": lengths, "paper": paper, "paper_adaptive": paper_adaptive}


def variants(segments: list[Segment], learn_cfg, eval_cfg, seed: int) -> dict:
    """{name: {skill: {hmm, viterbi, hmm_adaptive, viterbi_adaptive}}}: the HMMs refitted with each
    named option of ``evaluate.variants`` (learn keys over the run's), scored against all demonstrations."""
    out = {}
    base = settings(learn_cfg)
    for name, overrides in dict(eval_cfg.variants).items():
        cfg = {**base, **dict(overrides)}
        unknown = sorted(set(overrides) - set(base))
        if unknown:
            raise ValueError(f"evaluate.variants.{name}: {unknown} are not learn keys; expected some of "
                             + ", ".join(base))
        table = {}
        for skill, segs in demonstrations(segments).items():
            refs = [s.motions for s in segs]
            hmm = make_models(skill, refs, OmegaConf.create(cfg), seed)["hmm"].fit([list(r) for r in refs])
            generated = hmm_sequences(hmm, median_length(refs))
            fixed, adapt = both(generated, refs, eval_cfg)
            table[skill] = {"n_states": hmm.n_states, **fixed, **{f"{m}_adaptive": v for m, v in adapt.items()},
                            "generated": generated}
        out[name] = table
    return out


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
    """({skill: {part: {method: BLEU}}}, the same with the adaptive order, {skill: {part: {held_out,
    train, length}}})."""
    todo = list(splits(segments))
    table: dict[str, dict] = {}
    adaptive: dict[str, dict] = {}
    counts: dict[str, dict] = {}
    for skill, part, train, test in tqdm(todo, desc="leave-one-part-out", unit="split", disable=not progress):
        refs = [s.motions for s in train]
        n = median_length(refs)
        generated = generate(fit_skill(skill, refs, learn_cfg, seed), n)
        fixed, adapt = both(generated, [s.motions for s in test], eval_cfg)
        table.setdefault(skill, {})[part] = fixed
        adaptive.setdefault(skill, {})[part] = adapt
        counts.setdefault(skill, {})[part] = {"held_out": len(test), "train": len(train), "length": n}
    return table, adaptive, counts


def evaluate(segments: list[Segment], learn_cfg, eval_cfg, seed: int, models: dict | None = None,
             progress: bool = True) -> dict:
    """evaluation.json without ``closed_loop``: BLEU table (of ``models``, fitted here when not given),
    generated sequences, leave-one-part-out (when ``evaluate.leave_one_part_out``)."""
    models = fit_skills(segments, learn_cfg, seed) if models is None else models
    out = {"seed": seed, "learn": settings(learn_cfg), "skipped": missing(models),
           "bleu": bleu_table(segments, models, eval_cfg)}
    if eval_cfg.variants:
        out["variants"] = variants(segments, learn_cfg, eval_cfg, seed)
    if eval_cfg.leave_one_part_out:
        (out["leave_one_part_out"], out["leave_one_part_out_adaptive"],
         out["leave_one_part_out_counts"]) = leave_one_part_out(segments, learn_cfg, eval_cfg, seed, progress)
    return out
