"""Report sections of `workbench learn` / `workbench evaluate`: a run's evaluation.json and models/
beside the paper's values (workbench.experiments.amp_hmm.paper), and their aggregate over a sweep's seeds."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from workbench.experiments.amp_hmm import paper
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.figures import bleu_bars, hmm_panels, used_symbols
from workbench.experiments.amp_hmm.skills import load_models, read_index
from workbench.record.rundir import RunDir
from workbench.report import format as fmt
from workbench.report.document import Block, Figure, Heading, Para, Table

DIGITS = 3  # BLEU scores' decimals
METHODS = ("hmm", "viterbi", "gmr", "lwr")
PAPER_COLUMN = "paper (Fig. 9)"
PAPER_SHORT = "HMM close to 0.9; GMR, LWR much lower"


def read_evaluation(run_dir: Path) -> dict | None:
    path = RunDir(run_dir).evaluation
    return json.loads(path.read_text()) if path.is_file() else None


def _seq(seq) -> str:
    return " ".join(map(str, seq)) if seq else "-"


def _methods(rows: Iterable[dict]) -> list[str]:
    present = {m for row in rows for m in row}
    return [m for m in METHODS if m in present]


def bleu_blocks(ev: dict) -> list[Block]:
    b = ev["bleu"]
    table, methods = b["table"], _methods(b["table"].values())
    learn = ev.get("learn", {})
    blocks = [Heading("Skill sequences: BLEU against the demonstrations"),
              Para(f"BLEU settings: {b['settings']}. Each method's sequence is scored against all "
                   f"demonstrations (segments with every instruction ok) of its skill at once; its length is "
                   f"the median demonstration length of the skill. Seed {ev.get('seed', '-')}; learn settings: "
                   + ", ".join(f"`{k}={v}`" for k, v in learn.items() if k != "gmr_components") + "."),
              Para(paper.FIG9)]
    if ev.get("skipped"):
        blocks.append(Para("Skills without demonstrations (not learned): " + ", ".join(ev["skipped"]) + "."))
    rows = [[skill, str(b["demos"].get(skill, "-")), str(b.get("lengths", {}).get(skill, "-")),
             *[fmt.num(table[skill].get(m), DIGITS) for m in methods], PAPER_SHORT] for skill in table]
    blocks += [Table(["skill", "demos", "length", *methods, PAPER_COLUMN], rows),
               Figure("amp_bleu.png", bleu_bars(table, f"BLEU per skill and method ({b['settings']})"),
                      "BLEU per skill and method; dashed: the paper's HMM score (\"close to 0.9\")")]
    return blocks


def sequence_blocks(ev: dict) -> list[Block]:
    b = ev["bleu"]
    blocks: list[Block] = [Heading("Generated sequences beside the paper's"),
                           Para("Motion numbers of Table 1. *BLEU* scores each sequence against our "
                                "demonstrations; the paper's sequences (its section VI, as read in "
                                "`workbench/amp/paper.py`) are scored the same way.")]
    for skill, generated in b["generated"].items():
        theirs, their_bleu = {m: s.get(skill) for m, s in paper.GENERATED.items()}, b.get("paper", {}).get(skill, {})
        rows = [[m, _seq(generated.get(m)), fmt.num(b["table"][skill].get(m), DIGITS), _seq(theirs.get(m)),
                 fmt.num(their_bleu.get(m), DIGITS)]
                for m in _methods([generated])]
        blocks += [Heading(f"{skill} (length {b.get('lengths', {}).get(skill, '-')})", 3),
                   Table(["method", "ours", "BLEU", "paper", "paper's BLEU"], rows)]
    return blocks


def model_blocks(run_dir: Path, ev: dict) -> list[Block]:
    try:
        models_dir = RunDir(run_dir).models
        index, models = read_index(models_dir), load_models(models_dir)
    except (FileNotFoundError, ValueError) as exc:
        return [Heading("Learned HMMs"), Para(f"No models to show: {exc}")]
    blocks: list[Block] = [Heading("Learned HMMs")]
    if index.get("learn") != ev.get("learn") or index.get("seed") != ev.get("seed"):
        blocks.append(Para("Note: `models/` were fitted with other learn settings or another seed than "
                           "evaluation.json; re-run `workbench evaluate` to refit both."))
    blocks.append(Para("Per skill the transition matrix A and the emission matrix B (Table 2 style: the "
                       "columns are the motions the model emits, by motion number and name)."))
    for skill, by_method in models.items():
        hmm = by_method["hmm"]
        symbols = used_symbols(hmm.emissionprob_)
        blocks.append(Figure(f"amp_hmm_{skill}.png",
                             hmm_panels([("A", hmm.transmat_, None),
                                         ("B", hmm.emissionprob_[:, [s - 1 for s in symbols]], symbols)],
                                        f"{skill}: HMM with {hmm.n_states} states"),
                             f"{skill}: learned A and B"))
    if "grasp" in models:
        hmm = models["grasp"]["hmm"]
        symbols = used_symbols(hmm.emissionprob_)
        blocks += [Heading("Grasp HMM beside the paper's Table 2", 3),
                   Figure("amp_grasp_paper.png",
                          hmm_panels([("B, ours", hmm.emissionprob_[:, [s - 1 for s in symbols]], symbols),
                                      ("B, paper (Table 2)", np.asarray(paper.GRASP_B), list(paper.GRASP_B_SYMBOLS)),
                                      ("A, ours", hmm.transmat_, None),
                                      ("A, paper (VI.A)", np.asarray(paper.GRASP_A), None)],
                                     "grasp: ours beside the paper's"),
                          "grasp HMM: our B and A beside the paper's Table 2 B and its A")]
    return blocks


def lopo_blocks(ev: dict) -> list[Block]:
    lopo, counts = ev.get("leave_one_part_out"), ev.get("leave_one_part_out_counts", {})
    if lopo is None:
        return []
    blocks: list[Block] = [Heading("Leave one part out"),
                           Para("For every skill and every part with demonstrations of it: the models refitted "
                                "without that part's demonstrations, their sequence (of the median length of the "
                                "remaining demonstrations) scored against the held-out part's demonstrations only. "
                                "A skill that only one part shows has no split.")]
    methods = _methods(row for parts in lopo.values() for row in parts.values())
    rows = []
    for skill, parts in lopo.items():
        for part, row in parts.items():
            c = counts.get(skill, {}).get(part, {})
            rows.append([skill, part, str(c.get("held_out", "-")), str(c.get("train", "-")),
                         *[fmt.num(row.get(m), DIGITS) for m in methods]])
        rows.append([skill, "mean over parts", "", "",
                     *[fmt.num(np.mean([r[m] for r in parts.values()]), DIGITS) for m in methods]])
    blocks.append(Table(["skill", "held-out part", "held-out demos", "training demos", *methods], rows) if rows
                  else Para("No skill has demonstrations of two parts or more: no split."))
    return blocks


def closed_loop_blocks(ev: dict) -> list[Block]:
    loop = ev.get("closed_loop")
    if not loop:
        return []
    runs = loop.get("runs", [])
    rate = loop.get("success_rate")
    rows = [[str(r.get("seed", "-")), "yes" if r.get("success") else "no", str(r.get("outcome", "-")),
             fmt.num(None if r.get("lateral_error_mm") is None else 1e3 * r["lateral_error_mm"], 1),
             fmt.num(r.get("yaw_error_deg"), 2), fmt.num(r.get("depth_mm"), 2),
             f"`{Path(r['mcap']).name}`" if r.get("mcap") else "-"] for r in runs]
    return [Heading("Closed loop"),
            Para(f"Success rate {fmt.num(None if rate is None else 100 * rate, 0)} % over {len(runs)} seeded runs "
                 f"executing the generated sequences."),
            Table(["seed", "success", "outcome", "lateral error [µm]", "yaw error [deg]", "depth [mm]", "recording"],
                  rows)]


def amp_blocks(run_dir: Path) -> list[Block]:
    """Every AMP section of a run directory; [] when it has no evaluation.json."""
    ev = read_evaluation(run_dir)
    if ev is None or "bleu" not in ev:  # no evaluation, or another seed's (seed 001: workbench.experiments.precision.report)
        return []
    return [*bleu_blocks(ev), *sequence_blocks(ev), *model_blocks(Path(run_dir), ev), *lopo_blocks(ev),
            *closed_loop_blocks(ev)]


def amp_section(run) -> Iterable[Block]:
    """The report section (see sections.py)."""
    return amp_blocks(run.dir)


# -- sweep --------------------------------------------------------------------------------------
def mean_std(values: list, digits: int = DIGITS) -> str:
    """``workbench.report.format.mean_std`` with BLEU's decimals by default."""
    return fmt.mean_std(values, digits)


def sweep_blocks(groups: dict[str, list[Path]]) -> list[Block]:
    """BLEU per setting (the non-seed swept overrides), skill and method as mean ± std over the jobs
    with an evaluation.json, and their closed-loop success rate; [] when no job has one."""
    evals = {setting: [e for e in map(read_evaluation, jobs) if e is not None and "bleu" in e]
             for setting, jobs in groups.items()}
    if not any(evals.values()):
        return []
    rows = []
    for setting, evs in evals.items():
        skills = [s for s in SKILLS if any(s in e["bleu"]["table"] for e in evs)]
        rates = [100 * e["closed_loop"]["success_rate"] for e in evs
                 if (e.get("closed_loop") or {}).get("success_rate") is not None]
        for k, skill in enumerate(skills):
            scored = [e["bleu"]["table"][skill] for e in evs if skill in e["bleu"]["table"]]
            rows.append([(f"`{setting}`" if setting != "(all jobs)" else setting) if k == 0 else "", skill,
                         str(len(scored)), *[mean_std([t.get(m) for t in scored]) for m in METHODS],
                         mean_std(rates, 0) if k == 0 else ""])
    settings = next(e["bleu"]["settings"] for evs in evals.values() for e in evs)
    return [Heading("Skill sequences: BLEU over seeds"),
            Para(f"Mean ± sample standard deviation over the jobs of each setting (the swept overrides other than "
                 f"`seed`) that have an evaluation.json; {settings}. {paper.FIG9}"),
            Table(["setting", "skill", "jobs", *METHODS, "closed-loop success [%]"], rows)]
