"""Closed loop (seed 000, VI.C): the learned skills assemble a new part in the simulator.

For each skill of the new part (``evaluate.closed_loop_part``, a gear-piece going onto a
gear-shaft) the HMM generates a motion sequence of that skill's median demonstrated length.
Teach-pendant parameters, taught once, turn it into instructions: the teacher's script for the
new part, without any optional step, is the skill's taught procedure. **Binding** aligns the
generated motion numbers with the taught procedure's (``difflib.SequenceMatcher``: the longest
matching runs, in order); each aligned generated motion takes the taught instruction it aligns
with. What does not align is listed, never silently lost: ``dropped`` (generated motions with no
taught instruction at their place) and ``left_out`` (taught instructions no generated motion
asked for). A generated sequence that lacks one of the skill's essential motions altogether
(``evaluate.essential``, from section III.A; e.g. no ``11`` in insert2) cannot do the skill:
binding raises ``BindingError`` naming the skill and the motions.

**Fine-tuning** (the paper deploys its sequences "after finetuning"; ``evaluate.finetune``) is a
named, reported step after binding: the left-out taught instructions are put back at their taught
place. The closed loop runs the bound script as generated (``as_generated``) and, when something
was left out, the fine-tuned one; both success rates are reported.

The scripts are ``<run>/closed_loop/bound.amp`` (and ``finetuned.amp``); closed-loop seed s runs
them and is recorded like a demonstration (``<run>/closed_loop/seed_SS.mcap``, or
``finetuned_SS.mcap``; demo number 1000 + s: its own tray pose and placement error).
"""

from __future__ import annotations

import dataclasses
import difflib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

from workbench.cell import Cell
from workbench.errors import ConfigError
from workbench.experiment import structured
from workbench.experiments.amp_hmm import MOTION_NAMES
from workbench.experiments.amp_hmm.demo import AmpDemo
from workbench.experiments.amp_hmm.language import Instruction, Script
from workbench.experiments.amp_hmm.parser import parse
from workbench.experiments.amp_hmm.skills import load_lengths, skill_sequences
from workbench.experiments.amp_hmm.teacher import AmpTeacher
from workbench.record.recorder import Take, record_takes
from workbench.record.rundir import RunDir

DEMO_OFFSET = 1000  # closed-loop seed s records as demo 1000 + s


class BindingError(ValueError):
    """A generated sequence cannot be bound to its skill's taught procedure."""


@dataclass
class Binding:
    """One skill's generated motions bound to its taught procedure."""

    skill: str
    generated: list[int]
    instructions: list[Instruction]  # what runs, in order
    dropped: list[dict] = field(default_factory=list)  # {position, motion}: generated, not bound
    left_out: list[dict] = field(default_factory=list)  # {position, motion, instruction}: taught, not asked for

    def finetuned(self, taught: list[Instruction]) -> list[Instruction]:
        """The bound instructions with the left-out taught ones put back at their taught place."""
        keep = {id(i) for i in self.instructions}
        put_back = {m["position"] for m in self.left_out}
        return [i for k, i in enumerate(taught) if id(i) in keep or k in put_back]

    def summary(self) -> dict:
        return {"generated": self.generated, "bound": [i.motion for i in self.instructions],
                "dropped": self.dropped, "left_out": self.left_out}


def bind(skill: str, generated: list[int], taught: list[Instruction], essential=None) -> Binding:
    """Align ``generated`` with the taught procedure ``taught`` (see the module docstring); a
    sequence without one of the ``essential`` motions (default: every motion of ``taught``) is refused."""
    motions = [i.motion for i in taught]
    needed = set(motions) if essential is None else set(essential) & set(motions)
    absent = sorted(needed - set(generated))
    if absent:
        raise BindingError(f"{skill}: the generated sequence {' '.join(map(str, generated))} has no "
                           f"{', '.join(map(str, absent))} ({', '.join(MOTION_NAMES.get(m, '?') for m in absent)}), "
                           f"which the skill cannot do without (its taught procedure: {' '.join(map(str, motions))})")
    binding = Binding(skill, list(generated), [])
    matcher = difflib.SequenceMatcher(None, motions, list(generated), autojunk=False)
    for op, t0, t1, g0, g1 in matcher.get_opcodes():
        if op == "equal":
            binding.instructions += taught[t0:t1]
            continue
        binding.dropped += [{"position": g, "motion": generated[g]} for g in range(g0, g1)]
        binding.left_out += [{"position": t, "motion": motions[t], "instruction": taught[t].text()}
                             for t in range(t0, t1)]
    return binding


def taught_procedures(script: Script) -> dict[str, list[Instruction]]:
    """skill -> its instructions in the taught script, in order."""
    out: dict[str, list[Instruction]] = {}
    for instruction in script:
        out.setdefault(instruction.skill, []).append(instruction)
    return out


def loop_config(cfg, script: str = ""):
    """The run's config for closed-loop recordings: the new part alone, from ``script``."""
    cfg = structured(OmegaConf.to_container(cfg, resolve=True))
    cfg.demo.name, cfg.demo.script = "amp", script
    cfg.amp.order = [cfg.evaluate.closed_loop_part]
    return cfg


def taught_script(cfg) -> Script:
    """The new part's script as its teacher writes it, every position taught once: none of the
    optional extras (an early gripper opening, a second avoidance point, a re-measure)."""
    name = cfg.evaluate.closed_loop_part
    part = cfg.amp.parts[name]
    amp = OmegaConf.to_object(cfg.amp)
    for choice in (f.name for f in dataclasses.fields(amp) if f.name.startswith("p_")):
        setattr(amp, choice, 0.0)
    cell = Cell(cfg.physics, AmpDemo.cell_config(cfg, 0))
    try:
        teacher = AmpTeacher(name, part, amp, cell.cfg, np.random.default_rng(0))
        teacher.mam_top = cell.parts["basal"].support()[2]
        return parse(teacher.script(), source=f"<taught {name}>")
    finally:
        cell.close()


def bound_scripts(generated: dict[str, list[int]], taught: Script,
                  essential: dict | None = None) -> tuple[dict[str, Binding], Script, Script]:
    """(skill -> Binding, the script as generated, the fine-tuned script); ``essential``: skill ->
    the motions it cannot do without (``evaluate.essential``; default every taught motion)."""
    procedures = taught_procedures(taught)
    essential = essential or {}
    bindings = {skill: bind(skill, motions, procedures.get(skill, []), essential.get(skill))
                for skill, motions in generated.items()}
    as_generated = [i for b in bindings.values() for i in b.instructions]
    finetuned = [i for skill, b in bindings.items() for i in b.finetuned(procedures.get(skill, []))]
    return (bindings, Script(tuple(as_generated), "<closed loop>", dict(taught.points)),
            Script(tuple(finetuned), "<closed loop, fine-tuned>", dict(taught.points)))


def _run_seeds(cfg, script_path: Path, out_dir: Path, stem: str, n_seeds: int, what: str) -> list[dict]:
    """Closed-loop seeds 0..n_seeds-1 of ``script_path``, ``cfg.jobs`` at a time."""
    loop_cfg = loop_config(cfg, str(script_path))
    takes = [Take(loop_cfg, DEMO_OFFSET + s, out_dir / f"{stem}_{s:02d}", AmpDemo.teacher(loop_cfg, DEMO_OFFSET + s))
             for s in range(n_seeds)]
    return [{"seed": s, "success": summary["outcome"] == "success", "outcome": summary["outcome"],
             "lateral_error_mm": summary.get("lateral_error_m", float("nan")) * 1e3,
             "depth_mm": summary.get("depth_m", float("nan")) * 1e3,
             "yaw_error_deg": summary.get("yaw_error_deg"),
             "failed_instruction": summary.get("failed_instruction"), "mcap": summary["mcap"]}
            for s, summary in enumerate(record_takes(takes, int(cfg.jobs), what, "seed"))]


def _rate(runs: list[dict]) -> float:
    return float(np.mean([r["success"] for r in runs])) if runs else 0.0


def run_closed_loop(run_dir, cfg, models: dict, n_seeds: int) -> dict:
    """Assemble the new part ``n_seeds`` times with the generated sequences; the runs' summary."""
    name = cfg.evaluate.closed_loop_part
    if name not in cfg.amp.parts:
        raise ConfigError("evaluate.closed_loop_part", f"got {name!r}, expected a part of amp.parts: "
                          + ", ".join(cfg.amp.parts))
    skills = list(cfg.amp.parts[name].skills)
    absent = [s for s in skills if s not in models]
    if absent:
        raise ConfigError("evaluate.closed_loop_part", f"{name} needs skills {absent}, which no demonstration "
                          "in this run taught")
    lengths = load_lengths(RunDir(run_dir).models)
    generated = skill_sequences({s: models[s] for s in skills}, lengths, cfg.learn.generate)
    out_dir = RunDir.fresh_recordings(RunDir(run_dir).closed_loop)  # a new evaluation's recordings
    out = {"part": name, "skills": skills, "generated": generated, "runs": [], "success_rate": 0.0}
    try:
        bindings, as_generated, finetuned = bound_scripts(generated, taught_script(loop_config(cfg)),
                                                          {k: list(v) for k, v in cfg.evaluate.essential.items()})
    except BindingError as exc:
        return out | {"binding_error": str(exc)}
    out["binding"] = {skill: b.summary() for skill, b in bindings.items()}
    path = out_dir / "bound.amp"
    path.write_text(f"# {name}: the generated sequences {json.dumps(generated)} bound to taught parameters\n"
                    + as_generated.text())
    out |= {"script": str(path), "runs": _run_seeds(cfg, path, out_dir, "seed", n_seeds, f"closed loop {name}")}
    out["success_rate"] = _rate(out["runs"])
    if cfg.evaluate.finetune and any(b.left_out for b in bindings.values()):
        path = out_dir / "finetuned.amp"
        path.write_text(f"# {name}: bound.amp with the left-out taught instructions put back (fine-tuning)\n"
                        + finetuned.text())
        runs = _run_seeds(cfg, path, out_dir, "finetuned", n_seeds, f"closed loop {name}, fine-tuned")
        out["finetuned"] = {"script": str(path), "runs": runs, "success_rate": _rate(runs)}
    return out
