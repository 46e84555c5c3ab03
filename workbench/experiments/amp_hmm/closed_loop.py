"""Closed loop (seed 000, VI.C): the learned skills assemble a new part in the simulator.

For each skill of the new part (``evaluate.closed_loop_part``, a gear-piece going onto a
gear-shaft) the HMM generates a motion sequence of that skill's median demonstrated length.
Teach-pendant parameters, taught once, turn it into instructions: the teacher's script for the
new part gives, per skill and motion number, the instructions an engineer would use, in order.
The k-th occurrence of motion m in a generated sequence takes the k-th taught instruction of m
(the last one again when the sequence asks for more); a motion the skill has no taught
instruction for cannot be executed and is left out (listed as ``unbound``). Whether the part
ends up assembled is then up to the generated order and counts.

The bound script is ``<run>/closed_loop/bound.amp``; closed-loop seed s runs it and is recorded
like a demonstration (``<run>/closed_loop/seed_SS.mcap``, demo number 1000 + s: its own tray pose
and placement error).
"""

from __future__ import annotations

import json
from collections import defaultdict

import numpy as np
from omegaconf import OmegaConf
from tqdm import tqdm

from workbench.cell import Cell
from workbench.errors import ConfigError
from workbench.experiment import structured
from workbench.experiments.amp_hmm.demo import AmpDemo
from workbench.experiments.amp_hmm.language import Instruction, Script
from workbench.experiments.amp_hmm.parser import parse
from workbench.experiments.amp_hmm.skills import load_lengths, skill_sequences
from workbench.experiments.amp_hmm.teacher import AmpTeacher
from workbench.record.recorder import record_demo, stop_between_steps
from workbench.record.rundir import RunDir
from workbench.record.writer import Writer

DEMO_OFFSET = 1000  # closed-loop seed s records as demo 1000 + s


def teach_table(script: Script) -> dict[str, dict[int, list[Instruction]]]:
    """skill -> motion number -> the script's instructions of that motion, in order."""
    table: dict[str, dict[int, list[Instruction]]] = defaultdict(lambda: defaultdict(list))
    for instruction in script:
        table[instruction.skill][instruction.motion].append(instruction)
    return table


def bind(motions: list[int], taught: dict[int, list[Instruction]]) -> tuple[list[Instruction], list[int]]:
    """Instructions for a generated motion sequence, and the motions nothing was taught for."""
    used: dict[int, int] = defaultdict(int)
    out, unbound = [], []
    for m in motions:
        options = taught.get(m, [])
        if not options:
            unbound.append(m)
            continue
        out.append(options[min(used[m], len(options) - 1)])
        used[m] += 1
    return out, unbound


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
    amp.p_open_first = amp.p_second_avoid = amp.p_remeasure = amp.p_light_order = 0.0
    cell = Cell(cfg.physics, AmpDemo.cell_config(cfg, 0))
    try:
        teacher = AmpTeacher(name, part, amp, cell.cfg, np.random.default_rng(0))
        teacher.mam_top = cell.parts["basal"].support()[2]
        return parse(teacher.script(), source=f"<taught {name}>")
    finally:
        cell.close()


def bound_script(generated: dict[str, list[int]], taught: Script) -> tuple[Script, dict[str, list[int]]]:
    table = teach_table(taught)
    instructions, unbound = [], {}
    for skill, motions in generated.items():
        bound, unbound[skill] = bind(motions, table.get(skill, {}))
        instructions += bound
    return Script(tuple(instructions), "<closed loop>", dict(taught.points)), unbound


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
    script, unbound = bound_script(generated, taught_script(loop_config(cfg)))
    out_dir = RunDir(run_dir).closed_loop
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / "bound.amp"
    path.write_text(f"# {name}: the generated sequences {json.dumps(generated)} bound to taught parameters\n"
                    + script.text())
    runs = []
    loop_cfg = loop_config(cfg, str(path))
    with stop_between_steps() as stop, Writer(cfg.record.queue_size) as writer:
        for s in tqdm(range(n_seeds), desc=f"closed loop {name}", unit="seed"):
            summary = record_demo(loop_cfg, DEMO_OFFSET + s, out_dir / f"seed_{s:02d}", writer,
                                  AmpDemo.teacher(loop_cfg, DEMO_OFFSET + s), stop=stop)
            runs.append({"seed": s, "success": summary["outcome"] == "success", "outcome": summary["outcome"],
                         "lateral_error_mm": summary.get("lateral_error_m", float("nan")) * 1e3,
                         "depth_mm": summary.get("depth_m", float("nan")) * 1e3,
                         "yaw_error_deg": summary.get("yaw_error_deg"),
                         "failed_instruction": summary.get("failed_instruction"), "mcap": summary["mcap"]})
    return {"part": name, "skills": skills, "generated": generated, "unbound": unbound, "script": str(path),
            "runs": runs, "success_rate": float(np.mean([r["success"] for r in runs])) if runs else 0.0}
