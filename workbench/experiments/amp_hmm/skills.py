"""One model per skill and method, fitted on the segments of a run (seed 000, section V-VI).

Per skill: a left-to-right ``SkillHMM`` (its state count capped by the longest demonstration of
the skill), a ``GMRSequence`` with the paper's component count for the skill and an
``LWRSequence``. Only successful segments (outcome ``ok``, at least one motion) are demonstrations;
a skill without any is skipped. A skill's generated length is the median length of its
demonstrations (rounded half up).

Files: ``<dir>/<skill>/{hmm,gmr,lwr}.json`` and ``<dir>/skills.json`` (which skills were fitted,
their generated lengths, the learn settings and the seed).
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf

from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.segment import Segment, by_skill
from workbench.learn.baselines import GMRSequence, LWRSequence
from workbench.learn.hmm import SkillHMM
from workbench.learn.persist import ModelFileError, field_of, read_json

log = logging.getLogger(__name__)

MODELS = {"hmm": SkillHMM, "gmr": GMRSequence, "lwr": LWRSequence}  # method -> class, one file each
INDEX, FORMAT = "skills.json", "workbench.SkillModels/1"


def usable(segments: list[Segment]) -> list[Segment]:
    """The segments that are demonstrations: every instruction ok, at least one motion."""
    return [s for s in segments if s.outcome == "ok" and s.motions]


def demonstrations(segments: list[Segment]) -> dict[str, list[Segment]]:
    """skill -> its usable segments, in SKILLS order; skills without any are left out."""
    return {skill: segs for skill, segs in by_skill(usable(segments)).items() if segs}


def median_length(sequences) -> int:
    """The generated length of a skill: the median length of its demonstrations, rounded half up."""
    return int(math.floor(float(np.median([len(s) for s in sequences])) + 0.5))


def settings(learn_cfg) -> dict:
    """Learn settings as plain data (a LearnConfig or its DictConfig node)."""
    if isinstance(learn_cfg, DictConfig):
        return OmegaConf.to_container(learn_cfg, resolve=True)
    return dataclasses.asdict(learn_cfg)


def make_models(skill: str, sequences, learn_cfg, seed: int) -> dict:
    """Unfitted models of one skill, sized by its demonstrations."""
    components = dict(learn_cfg.gmr_components).get(skill)
    if components is None:
        raise ValueError(f"learn.gmr_components.{skill}: expected a number of Gaussian components for "
                         f"skill {skill!r}, none given")
    states = int(learn_cfg.n_states) or median_length(sequences)
    return {"hmm": SkillHMM(n_states=max(1, min(states, max(len(s) for s in sequences))),
                            max_jump=int(learn_cfg.max_jump), n_iter=int(learn_cfg.n_iter),
                            n_init=int(learn_cfg.n_init), random_state=seed),
            "gmr": GMRSequence(int(components), random_state=seed),
            "lwr": LWRSequence(float(learn_cfg.lwr_bandwidth))}


def fit_skill(skill: str, sequences, learn_cfg, seed: int) -> dict:
    sequences = [list(s) for s in sequences]
    return {method: model.fit(sequences) for method, model in make_models(skill, sequences, learn_cfg, seed).items()}


def fit_skills(segments: list[Segment], learn_cfg, seed: int) -> dict[str, dict]:
    """skill -> {method: fitted model}; skills without demonstrations are skipped (logged)."""
    demos = demonstrations(segments)
    for skill in missing(demos):
        log.warning("learn: skill %r skipped: no successful segment of it", skill)
    return {skill: fit_skill(skill, [s.motions for s in segs], learn_cfg, seed) for skill, segs in demos.items()}


def missing(fitted) -> list[str]:
    """The skills (of SKILLS) not among ``fitted``'s keys."""
    return [skill for skill in SKILLS if skill not in fitted]


def hmm_sequences(hmm: SkillHMM, n: int) -> dict[str, list[int]]:
    """{hmm: eq. 8-10 + stall rule, viterbi: most_likely}, n motions each."""
    return {"hmm": hmm.generate(n), "viterbi": hmm.most_likely(n)}


def generate(models: dict, n: int) -> dict[str, list[int]]:
    """method -> n generated motions: hmm (eq. 8-10 + stall rule), viterbi (most_likely), gmr, lwr."""
    return {**hmm_sequences(models["hmm"], n), "gmr": models["gmr"].generate(n), "lwr": models["lwr"].generate(n)}


def hmm_sequence(hmm: SkillHMM, n: int, mode: str = "greedy") -> list[int]:
    """The HMM's sequence by ``learn.generate``: greedy (eq. 8-10 + stall rule) or viterbi."""
    if mode == "greedy":
        return hmm.generate(n)
    if mode == "viterbi":
        return hmm.most_likely(n)
    raise ValueError(f"learn.generate: expected greedy or viterbi, got {mode!r}")


def skill_lengths(segments: list[Segment]) -> dict[str, int]:
    """skill -> generated length (median demonstration length) of the skills that have demonstrations."""
    return {skill: median_length([s.motions for s in segs]) for skill, segs in demonstrations(segments).items()}


def describe(segments: list[Segment]) -> dict[str, dict]:
    """skill -> {segments, parts, length}: what each skill was fitted on."""
    return {skill: {"segments": len(segs), "parts": sorted({s.part for s in segs}),
                    "length": median_length([s.motions for s in segs])}
            for skill, segs in demonstrations(segments).items()}


def skill_sequences(models: dict[str, dict], lengths: dict[str, int], mode: str = "greedy") -> dict[str, list[int]]:
    """skill -> the HMM's sequence of the skill's generated length, by ``learn.generate`` (what a
    closed loop executes)."""
    return {skill: hmm_sequence(by_method["hmm"], lengths[skill], mode) for skill, by_method in models.items()}


# -- persistence (JSON) -------------------------------------------------------------------------
def save_models(models: dict[str, dict], directory, data: dict[str, dict], **meta) -> Path:
    """``directory``/<skill>/<method>.json per model and the index skills.json (``data`` =
    describe(segments): lengths, segment counts; ``meta`` e.g. seed, learn settings); returns its
    path. Model files of skills fitted before but not now are removed."""
    directory = Path(directory)
    for skill in SKILLS:
        for method in MODELS:
            (directory / skill / f"{method}.json").unlink(missing_ok=True)
    index = {}
    for skill, by_method in models.items():
        (directory / skill).mkdir(parents=True, exist_ok=True)
        for method, model in by_method.items():
            model.save(directory / skill / f"{method}.json")
        index[skill] = {**data[skill], "n_states": by_method["hmm"].n_states,
                        "gmr_components": by_method["gmr"].n_components_}
    path = directory / INDEX
    path.write_text(json.dumps({"format": FORMAT, **meta, "skills": index}, indent=1))
    return path


def read_index(directory) -> dict:
    """skills.json of a models directory: {format, seed, learn, skills: {skill: {length, ...}}}."""
    path = Path(directory) / INDEX
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no skill models here; fit them with `workbench learn run=<run dir>`")
    data = read_json(path, f"{FORMAT} index")
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        found = data.get("format") if isinstance(data, dict) else None
        raise ModelFileError(path, f"format: expected {FORMAT!r}, got {found!r}", found, FORMAT)
    for skill, info in field_of(data, path, "skills", dict).items():
        field_of(info, path, "length", int, f"skills.{skill}.")
    return data


def load_models(directory) -> dict[str, dict]:
    """skill -> {method: model}, as save_models wrote them."""
    directory = Path(directory)
    return {skill: {method: cls.load(directory / skill / f"{method}.json") for method, cls in MODELS.items()}
            for skill in read_index(directory)["skills"]}


def load_lengths(directory) -> dict[str, int]:
    """skill -> generated length (the median demonstration length) of a models directory."""
    return {skill: info["length"] for skill, info in read_index(directory)["skills"].items()}
