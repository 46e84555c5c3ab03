"""Report sections of `workbench learn` / `workbench evaluate`: a run's evaluation.json and models/
beside the paper's values (workbench.experiments.amp_hmm.paper), and their aggregate over a sweep's seeds."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable

import numpy as np

from workbench.errors import RecordingError
from workbench.experiments.amp_hmm import paper, paper_figures
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.figures import bleu_bars, hmm_panels, used_symbols
from workbench.experiments.amp_hmm.segment import run_segments
from workbench.experiments.amp_hmm.skills import demonstrations, load_models, read_index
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
    adaptive = b.get("adaptive", {})
    learn = ev.get("learn", {})
    blocks = [Heading("Skill sequences: BLEU against the demonstrations"),
              Para(f"BLEU settings: {b['settings']}. Each method's sequence is scored against all "
                   f"demonstrations (segments with every instruction ok) of its skill at once; its length is "
                   f"the median demonstration length of the skill. *order {b['order']}* uses n-grams up to "
                   f"{b['order']}; *adaptive* up to min({b['order']}, sequence length), so a sequence shorter than "
                   f"{b['order']} is not 0 by construction. Seed {ev.get('seed', '-')}; learn settings: "
                   + ", ".join(f"`{k}={v}`" for k, v in learn.items() if k != "gmr_components") + "."),
              Para(paper.FIG9)]
    if ev.get("skipped"):
        blocks.append(Para("Skills without demonstrations (not learned): " + ", ".join(ev["skipped"]) + "."))
    cell = lambda skill, m: f"{fmt.num(table[skill].get(m), DIGITS)} / {fmt.num(adaptive.get(skill, {}).get(m), DIGITS)}"  # noqa: E731
    rows = [[skill, str(b["demos"].get(skill, "-")), str(b.get("distinct", {}).get(skill, "-")),
             str(b.get("lengths", {}).get(skill, "-")), *[cell(skill, m) for m in methods], PAPER_SHORT]
            for skill in table]
    blocks += [Table(["skill", "demos", "distinct sequences", "length",
                      *[f"{m} (order {b['order']} / adaptive)" for m in methods], PAPER_COLUMN], rows),
               Figure("amp_bleu.png", bleu_bars(table, f"BLEU per skill and method ({b['settings']})"),
                      "BLEU per skill and method (fixed order); dashed: the paper's HMM score (\"close to 0.9\")")]
    if adaptive:
        blocks.append(Figure("amp_bleu_adaptive.png", bleu_bars(adaptive, "BLEU per skill and method, adaptive order"),
                             "BLEU per skill and method, adaptive order"))
    return blocks + variant_blocks(ev)


def variant_blocks(ev: dict) -> list[Block]:
    variants = ev.get("variants")
    if not variants:
        return []
    b = ev["bleu"]
    rows = [["default", skill, "-", *(f"{fmt.num(b['table'][skill].get(m), DIGITS)} / "
                                      f"{fmt.num(b.get('adaptive', {}).get(skill, {}).get(m), DIGITS)}"
                                      for m in ("hmm", "viterbi"))] for skill in b["table"]]
    for name, table in variants.items():
        rows += [[f"`{name}`", skill, str(row["n_states"]),
                  *(f"{fmt.num(row.get(m), DIGITS)} / {fmt.num(row.get(f'{m}_adaptive'), DIGITS)}"
                    for m in ("hmm", "viterbi"))] for skill, row in table.items()]
    return [Heading("HMM options beside the default", 3),
            Para("The HMMs refitted with each named option (`evaluate.variants`, learn keys over the run's), "
                 "BLEU against all demonstrations (fixed order / adaptive)."),
            Table(["setting", "skill", "states", "hmm", "viterbi"], rows)]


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
    adaptive = ev.get("leave_one_part_out_adaptive", {})
    blocks: list[Block] = [Heading("Leave one part out"),
                           Para("For every skill and every part with demonstrations of it: the models refitted "
                                "without that part's demonstrations, their sequence (of the median length of the "
                                "remaining demonstrations) scored against the held-out part's demonstrations only "
                                "(fixed order / adaptive). A skill that only one part shows has no split.")]
    methods = _methods(row for parts in lopo.values() for row in parts.values())

    def pair(fixed: dict, adapt: dict, m: str) -> str:
        return f"{fmt.num(fixed.get(m), DIGITS)} / {fmt.num(adapt.get(m), DIGITS)}"

    rows = []
    for skill, parts in lopo.items():
        for part, row in parts.items():
            c = counts.get(skill, {}).get(part, {})
            rows.append([skill, part, str(c.get("held_out", "-")), str(c.get("train", "-")),
                         *[pair(row, adaptive.get(skill, {}).get(part, {}), m) for m in methods]])
        means = lambda t: {m: np.mean([r[m] for r in t.values()]) for m in methods} if t else {}  # noqa: E731
        rows.append([skill, "mean over parts", "", "",
                     *[pair(means(parts), means(adaptive.get(skill, {})), m) for m in methods]])
    blocks.append(Table(["skill", "held-out part", "held-out demos", "training demos", *methods], rows) if rows
                  else Para("No skill has demonstrations of two parts or more: no split."))
    return blocks


def _runs_table(runs: list[dict]) -> Table:
    rows = [[str(r.get("seed", "-")), "yes" if r.get("success") else "no", str(r.get("outcome", "-")),
             fmt.num(None if r.get("lateral_error_mm") is None else 1e3 * r["lateral_error_mm"], 1),
             fmt.num(r.get("yaw_error_deg"), 2), fmt.num(r.get("depth_mm"), 2), str(r.get("failed_instruction") or ""),
             f"`{Path(r['mcap']).name}`" if r.get("mcap") else "-"] for r in runs]
    return Table(["seed", "success", "outcome", "lateral error [µm]", "yaw error [deg]", "depth [mm]",
                  "failed instruction", "recording"], rows)


def _listed(items: list[dict], key: str) -> str:
    return ", ".join(f"{i['motion']}" + (f" (`{i[key]}`)" if key in i else f" at {i['position']}") for i in items) or "-"


def closed_loop_blocks(ev: dict) -> list[Block]:
    loop = ev.get("closed_loop")
    if not loop:
        return []
    blocks: list[Block] = [Heading("Closed loop"),
                           Para(f"The learned skills assemble `{loop.get('part')}` (skills {', '.join(loop.get('skills', []))}; "
                                "never demonstrated as a whole): each skill's HMM sequence is aligned with the skill's "
                                "taught procedure and takes its taught parameters (binding); what does not align is "
                                "listed below, never silently lost.")]
    if loop.get("binding_error"):
        return blocks + [Para(f"**Not run: binding refused a generated sequence.** {loop['binding_error']}")]
    rows = [[skill, _seq(b["generated"]), _seq(b["bound"]), _listed(b["dropped"], "_"),
             _listed(b["left_out"], "instruction")] for skill, b in loop.get("binding", {}).items()]
    blocks.append(Table(["skill", "generated", "bound (executed)", "dropped (generated, not bound)",
                         "left out (taught, not asked for)"], rows))
    runs = loop.get("runs", [])
    rate = loop.get("success_rate")
    blocks += [Para(f"**As generated:** success rate {fmt.num(None if rate is None else 100 * rate, 0)} % over "
                    f"{len(runs)} seeded runs of the bound script."), _runs_table(runs)]
    tuned = loop.get("finetuned")
    if tuned:
        blocks += [Para(f"**Fine-tuned** (the left-out taught instructions put back at their taught place, the "
                        f"paper's \"after finetuning\"): success rate {fmt.num(100 * tuned['success_rate'], 0)} % over "
                        f"{len(tuned['runs'])} runs."), _runs_table(tuned["runs"])]
    return blocks


def figure_blocks(run_dir: Path, ev: dict) -> list[Block]:
    """The paper's Fig. 7 and Fig. 8 from this run's demonstrations and models."""
    try:
        segments = run_segments(run_dir)
        models = load_models(RunDir(run_dir).models)
    except (FileNotFoundError, ValueError, RecordingError) as exc:
        return [Heading("The paper's figures from our data"), Para(f"Not drawn: {exc}")]
    demos = {skill: [list(s.motions) for s in segs] for skill, segs in demonstrations(segments).items()}
    return [Heading("The paper's figures from our data"),
            Figure("amp_fig7_motions.png", paper_figures.motion_data(segments),
                   "Fig. 7: the motion numbers of every demonstration, coloured by skill"),
            Figure("amp_fig8_regression.png",
                   paper_figures.regression_curves(models, demos, ev["bleu"].get("lengths", {})),
                   "Fig. 8: LWR and GMR regression curves (green) over the demonstrations (red); dotted: the "
                   "generated length")]


def closed_loop_figures(ev: dict) -> list[Block]:
    """Fig. 10 and Fig. 11 of the first successful closed-loop run (as generated, else fine-tuned),
    else of the first run."""
    loop = ev.get("closed_loop") or {}
    runs = [r for r in loop.get("runs", []) + (loop.get("finetuned") or {}).get("runs", [])
            if r.get("mcap") and Path(r["mcap"]).is_file()]
    mcap = next((Path(r["mcap"]) for r in sorted(runs, key=lambda r: not r.get("success"))), None)
    if mcap is None:
        return []
    return [Figure(f"amp_fig10_{mcap.stem}.png", paper_figures.module_trajectories(mcap),
                   f"Fig. 10: module trajectories of closed-loop run {mcap.stem}; *: IO instructions"),
            Figure(f"amp_fig11_{mcap.stem}.png", paper_figures.assembly_keyframes(mcap),
                   f"Fig. 11: the gear assembly in closed-loop run {mcap.stem}, at the start and the end of each skill")]


def amp_blocks(run_dir: Path) -> list[Block]:
    """Every AMP section of a run directory; [] when it has no evaluation.json."""
    ev = read_evaluation(run_dir)
    if ev is None or "bleu" not in ev:  # no evaluation, or another seed's (seed 001: workbench.experiments.precision.report)
        return []
    return [*bleu_blocks(ev), *sequence_blocks(ev), *model_blocks(Path(run_dir), ev), *lopo_blocks(ev),
            *figure_blocks(Path(run_dir), ev), *closed_loop_blocks(ev), *closed_loop_figures(ev)]


def amp_section(run) -> Iterable[Block]:
    """The report section (see sections.py)."""
    return amp_blocks(run.dir)


# -- sweep --------------------------------------------------------------------------------------
def mean_std(values: list, digits: int = DIGITS) -> str:
    """``workbench.report.format.mean_std`` with BLEU's decimals by default."""
    return fmt.mean_std(values, digits)


def _lopo_means(ev: dict, key: str) -> dict[str, dict[str, float]]:
    """skill -> method -> the mean over held-out parts of one evaluation's leave-one-part-out table."""
    return {skill: {m: float(np.mean([row[m] for row in parts.values()])) for m in METHODS
                    if all(m in row for row in parts.values())}
            for skill, parts in (ev.get(key) or {}).items() if parts}


# (title, how to get {skill: {method: score}} from one evaluation.json) per aggregated table
SWEEP_TABLES = (
    ("order {order}", lambda e: e["bleu"]["table"]),
    ("adaptive order", lambda e: e["bleu"].get("adaptive", {})),
    ("the paper's sequences against our demonstrations, order {order}", lambda e: e["bleu"].get("paper", {})),
    ("the paper's sequences against our demonstrations, adaptive order", lambda e: e["bleu"].get("paper_adaptive", {})),
    ("leave one part out (mean over the held-out parts), order {order}",
     lambda e: _lopo_means(e, "leave_one_part_out")),
    ("leave one part out (mean over the held-out parts), adaptive order",
     lambda e: _lopo_means(e, "leave_one_part_out_adaptive")),
)


def _loop_rate(ev: dict, finetuned: bool = False) -> float | None:
    loop = ev.get("closed_loop") or {}
    loop = loop.get("finetuned") or {} if finetuned else loop
    rate = loop.get("success_rate")
    return None if rate is None else 100 * rate


def sweep_blocks(groups: dict[str, list[Path]]) -> list[Block]:
    """BLEU per setting (the non-seed swept overrides), skill and method as mean ± std over the jobs
    with an evaluation.json (fixed and adaptive order, the paper's sequences, leave-one-part-out),
    and their closed-loop success rates; [] when no job has one."""
    evals = {setting: [e for e in map(read_evaluation, jobs) if e is not None and "bleu" in e]
             for setting, jobs in groups.items()}
    if not any(evals.values()):
        return []
    first = next(e for evs in evals.values() for e in evs)
    settings, order = first["bleu"]["settings"], first["bleu"]["order"]
    blocks: list[Block] = [
        Heading("Skill sequences: BLEU over seeds"),
        Para(f"Mean ± sample standard deviation over the jobs of each setting (the swept overrides other than "
             f"`seed`) that have an evaluation.json; {settings}. {paper.FIG9}")]
    for title, get in SWEEP_TABLES:
        rows = []
        for setting, evs in evals.items():
            tables = [get(e) for e in evs]
            skills = [s for s in SKILLS if any(s in t for t in tables)]
            for k, skill in enumerate(skills):
                scored = [t[skill] for t in tables if skill in t]
                methods = [m for m in METHODS if any(m in t for t in scored)]
                rows.append([(f"`{setting}`" if setting != "(all jobs)" else setting) if k == 0 else "", skill,
                             str(len(scored)), *[mean_std([t.get(m) for t in scored]) if m in methods else "-"
                                                 for m in METHODS]])
        if rows:
            blocks += [Heading(f"BLEU, {title.format(order=order)}", 3),
                       Table(["setting", "skill", "jobs", *METHODS], rows)]
    rows = []
    for setting, evs in evals.items():
        generated = [r for r in (_loop_rate(e) for e in evs) if r is not None]
        tuned = [r for r in (_loop_rate(e, True) for e in evs) if r is not None]
        refused = sum(1 for e in evs if (e.get("closed_loop") or {}).get("binding_error"))
        rows.append([f"`{setting}`" if setting != "(all jobs)" else setting, str(len(generated)), mean_std(generated, 0),
                     mean_std(tuned, 0) if tuned else "-", str(refused)])
    return blocks + [Heading("Closed loop over seeds", 3),
                     Table(["setting", "jobs with a closed loop", "success as generated [%]", "fine-tuned [%]",
                            "jobs whose binding was refused"], rows)]
