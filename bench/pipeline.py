"""Where a newcomer's run spends its time: each stage of each preset's protocol (``Protocol``, the
sizes `workbench reproduce` runs), measured in one run.

Per preset (default: every preset with a protocol) at ``--size`` (quick, as `make demo`):

* ``record``, in this process, serial (``jobs=1`` where the config has it): wall time, this
  process's CPU (the simulation: physics, teacher, rendering, sampling) and its children's (the
  writer process: MCAP and Rerun), simulated seconds per wall second, physics steps per second;
* the same cell stepped bare (``Cell.step`` only: no teacher, no cameras, nothing recorded) for as
  many steps, in this run: steps per second, and the recorded loop's steps/s as a fraction of it
  (the goal: >= 0.8);
* ``learn``, ``evaluate``, ``report``: the `workbench` commands of the protocol, wall and CPU time
  (their library imports included: each is a new process).

The writer's share of a core is its CPU seconds over the record stage's wall seconds.

    .venv/bin/python bench/pipeline.py [--size quick|full] [--presets pick_insert amp_hmm] [--work DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from workbench.apps import CONF_DIR  # noqa: E402
from workbench.cell import Cell  # noqa: E402
from workbench.experiment import experiments, record, register_configs  # noqa: E402
from workbench.record.rundir import RunDir  # noqa: E402

WORKBENCH = str(Path(sys.executable).parent / "workbench")


def cpu() -> tuple[float, float]:
    """CPU seconds (user + system) of this process and of its finished children."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


def record_stage(args: list[str], run_dir: Path) -> dict:
    """The protocol's record stage in this process: wall, simulation and writer CPU, steps."""
    overrides = [a for a in args[1:] if not a.startswith("hydra.")]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=overrides)
    if "jobs" in cfg:  # serial: the writer is then the only child process
        cfg.jobs = 1
    cfg.record.rerun = True
    RunDir(run_dir).write_config(OmegaConf.to_yaml(cfg, resolve=True))  # as Hydra writes it: what learn reads
    (own0, kids0), t0 = cpu(), time.perf_counter()
    run = record(cfg, run_dir)
    wall = time.perf_counter() - t0
    own1, kids1 = cpu()
    steps = sum(int(d.get("steps", 0)) for d in run["demos"])
    return {"wall": wall, "sim_cpu": own1 - own0, "writer_cpu": kids1 - kids0, "steps": steps,
            "sim_s": steps * float(cfg.physics.dt), "cfg": cfg}


def bare_steps_per_s(cfg, steps: int) -> float:
    """The same cell (demo 0's cell config, the run's seed) stepped ``steps`` times, nothing else."""
    from workbench.experiment import for_config

    cell_cfg, _ = for_config(cfg).teacher(cfg, 0)
    with Cell(cfg.physics, cell_cfg, seed=int(cfg.seed)) as cell:
        cell.step()
        t0 = time.perf_counter()
        for _ in range(steps):
            cell.step()
        return steps / (time.perf_counter() - t0)


def command_stage(args: list[str]) -> dict:
    """A `workbench` command: wall and CPU (its own process and children)."""
    _, kids0 = cpu()
    t0 = time.perf_counter()
    out = subprocess.run([WORKBENCH, *args], capture_output=True, text=True)
    wall = time.perf_counter() - t0
    _, kids1 = cpu()
    if out.returncode != 0:
        raise SystemExit(f"`workbench {' '.join(args)}` failed:\n{out.stderr[-3000:]}")
    return {"wall": wall, "cpu": kids1 - kids0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", choices=("quick", "full"), default="quick")
    ap.add_argument("--presets", nargs="*", help="presets to run (default: every preset with a protocol)")
    ap.add_argument("--work", help="where the runs and reports go (default: a temporary folder)")
    ap.add_argument("--bare-steps", type=int, default=3000, help="at most this many bare steps per cell")
    args = ap.parse_args()
    register_configs()
    protocols = {p.preset: p for exp in experiments().values() for p in exp.protocols()}
    presets = args.presets or list(protocols)
    unknown = sorted(set(presets) - set(protocols))
    if unknown:
        raise SystemExit(f"--presets: no protocol for {unknown}; expected some of {sorted(protocols)}")
    work = Path(args.work or tempfile.mkdtemp(prefix="bench-pipeline-"))
    rows = []
    for preset in presets:
        run_dir, reports = work / "recordings" / preset, work / "reports"
        for stage, cmd in protocols[preset].commands(args.size, run_dir, reports):
            if stage == "record":
                r = record_stage(cmd, run_dir)
                bare = bare_steps_per_s(r["cfg"], min(args.bare_steps, max(r["steps"], 1)))
                rows.append({"preset": preset, "stage": stage, "wall": r["wall"], "cpu": r["sim_cpu"] + r["writer_cpu"],
                             "sim_s": r["sim_s"], "steps_per_s": r["steps"] / r["wall"], "bare_steps_per_s": bare,
                             "writer_share": r["writer_cpu"] / r["wall"]})
            else:
                rows.append({"preset": preset, "stage": stage, **command_stage(cmd)})
            print(f"  {preset} {stage}: {rows[-1]['wall']:.1f} s", flush=True)
    print(f"\nbench/pipeline.py --size {args.size}: wall and CPU seconds per stage; record in this process "
          f"(serial), bare = the same cell stepped alone in this run; work folder {work}")
    print(f"{'preset':22} {'stage':9} {'wall s':>7} {'CPU s':>7} {'sim s':>6} {'sim/wall':>8} {'steps/s':>8} "
          f"{'bare':>8} {'rec/bare':>8} {'writer':>7}")
    for r in rows:
        line = f"{r['preset']:22} {r['stage']:9} {r['wall']:7.1f} {r['cpu']:7.1f}"
        if r["stage"] == "record":
            line += (f" {r['sim_s']:6.1f} {r['sim_s'] / r['wall']:8.2f} {r['steps_per_s']:8.0f} "
                     f"{r['bare_steps_per_s']:8.0f} {r['steps_per_s'] / r['bare_steps_per_s']:8.2f} "
                     f"{r['writer_share']:7.2f}")
        print(line)
    total = sum(r["wall"] for r in rows)
    print(f"{'total':22} {'':9} {total:7.1f} {sum(r['cpu'] for r in rows):7.1f}")
    (work / "pipeline.json").write_text(json.dumps(rows, indent=1, default=float))


if __name__ == "__main__":
    main()
