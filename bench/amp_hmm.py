"""Seed 000's data set end to end, timed: record the 13 parts, learn, evaluate, report.

Stages and what each is compared with, measured in the same run:
  record    ``record_run`` of the AMP demonstrations (both sinks); its overhead on the first
            ``--baseline`` demos: the bare loop (teacher, executor, physics and camera rendering,
            nothing recorded, a) against ``record_run`` of the same demos (b), sim s per wall s, b / a;
  learn     ``fit_skills`` (HMM, GMR, LWR per skill), against the HMM fits alone;
  evaluate  BLEU table and leave-one-part-out (``workbench.experiments.amp_hmm.evaluation.evaluate``), and
            ``--closed-loop`` closed-loop runs (recorded), s per run;
  report    ``build_report`` on the run (markdown + HTML, figures).

    .venv/bin/python bench/amp_hmm.py [--demos 13] [--baseline 2] [--closed-loop 2] [--out DIR] [override ...]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from record_throughput import bare_loop, compose_config, table  # noqa: E402


def timed(fn, *args, **kw):
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--demos", type=int, default=13)
    ap.add_argument("--baseline", type=int, default=2, help="demos the bare loop runs")
    ap.add_argument("--closed-loop", type=int, default=2, help="closed-loop runs to time")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="where the run goes (default: a temp dir)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides of conf/config.yaml")
    args = ap.parse_args()

    from workbench.experiment import record as record_run
    from workbench.experiments.amp_hmm.closed_loop import run_closed_loop
    from workbench.experiments.amp_hmm.evaluation import evaluate
    from workbench.experiments.amp_hmm.segment import run_segments
    from workbench.experiments.amp_hmm.skills import demonstrations, describe, fit_skills, make_models, save_models
    from workbench.report import build_report

    base = ["experiment=amp_hmm", f"seed={args.seed}", *args.overrides]
    cfg = compose_config([*base, f"demos={args.demos}"])
    out = args.out or Path(tempfile.mkdtemp(prefix="bench-amp-hmm-"))
    run_dir = out / "run"

    # recording overhead on identical work: the first --baseline demos, bare and recorded
    base_cfg = compose_config([*base, f"demos={args.baseline}"])
    steps_a, wall_a, _ = bare_loop(base_cfg)
    small, wall_a2 = timed(record_run, base_cfg, out / "baseline_recorded")
    sim_a, sim_a2 = steps_a * cfg.physics.dt, sum(d["steps"] for d in small["demos"]) * cfg.physics.dt
    run, wall_b = timed(record_run, cfg, run_dir)
    steps_b = sum(d["steps"] for d in run["demos"])
    sim_b = steps_b * cfg.physics.dt
    inserted = sum(d["outcome"] == "success" for d in run["demos"])

    segments, wall_seg = timed(run_segments, run_dir)
    models, wall_fit = timed(fit_skills, segments, cfg.learn, cfg.seed)
    t0 = time.perf_counter()
    for skill, segs in demonstrations(segments).items():
        seqs = [list(s.motions) for s in segs]
        make_models(skill, seqs, cfg.learn, cfg.seed)["hmm"].fit(seqs)
    wall_hmm = time.perf_counter() - t0
    save_models(models, run_dir / "models", describe(segments), seed=cfg.seed)
    evaluation, wall_eval = timed(evaluate, segments, cfg.learn, cfg.evaluate, cfg.seed, models=models)
    loop, wall_loop = (None, 0.0)
    if args.closed_loop > 0:
        loop, wall_loop = timed(run_closed_loop, run_dir, cfg, models, args.closed_loop)
    (run_dir / "evaluation.json").write_text(json.dumps(evaluation | ({"closed_loop": loop} if loop else {}), indent=1))
    _, wall_report = timed(build_report, run_dir, out / "report")

    rows = [("stage", "wall [s]", "figure", "against"),
            ("bare loop (a)", f"{wall_a:.1f}", f"{sim_a / wall_a:.2f} sim s / s", f"first {args.baseline} demos"),
            ("record (b), same demos", f"{wall_a2:.1f}", f"{sim_a2 / wall_a2:.2f} sim s / s",
             f"b/a = {(sim_a2 / wall_a2) / (sim_a / wall_a):.2f}"),
            (f"record, {args.demos} demos", f"{wall_b:.1f}", f"{sim_b / wall_b:.2f} sim s / s",
             f"{wall_b / args.demos:.1f} s / demo"),
            ("segment (read MCAP)", f"{wall_seg:.2f}", f"{len(segments)} segments", ""),
            ("learn: fit_skills", f"{wall_fit:.2f}", f"{len(models)} skills x 3 methods",
             f"HMM alone {wall_hmm:.2f} s"),
            ("evaluate: BLEU + LOPO", f"{wall_eval:.2f}", "", ""),
            ("closed loop", f"{wall_loop:.1f}",
             f"{wall_loop / max(args.closed_loop, 1):.1f} s / run" if loop else "-",
             f"success {loop['success_rate']:.0%}" if loop else ""),
            ("report", f"{wall_report:.2f}", "", "")]
    print(f"seed 000 data set: {args.demos} demos ({inserted} assembled), {sim_b:.0f} s simulated, run in {run_dir}")
    print(table(rows))
    print("BLEU (" + evaluation["bleu"]["settings"] + "):")
    for skill, row in evaluation["bleu"]["table"].items():
        print(f"  {skill:10s} " + "  ".join(f"{m} {v:.3f}" for m, v in row.items()))


if __name__ == "__main__":
    main()
