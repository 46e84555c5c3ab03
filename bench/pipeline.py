"""Where a newcomer's run spends its time: each stage of each preset's protocol (``Protocol``, the
sizes `workbench reproduce` runs), measured in one run.

Per preset (default: every preset with a protocol) at ``--size`` (quick, as `make demo`):

* ``record``, in this process, serial (``jobs=1`` where the config has it): wall time, this
  process's CPU (the simulation: physics, teacher, on-demand rendering, sampling) and its
  children's (the writer process: MCAP and Rerun; the render process: the cameras with a rate,
  ``record.render=process``), simulated seconds per wall second, physics steps per second;
* the physics share of the recording loop, the goal's measure: the demos' tick loops (each
  teacher's ``run``) timed, and the ``Cell.step`` calls inside them (wrapped here, in the bench
  only): the loop's steps/s against the same steps stepped bare, i.e. the time inside
  ``Cell.step`` over the loop's (the goal: >= 0.8); also the wait for the writer (and the render
  process) to finish each demo's files after its loop (``close``: work the loop left behind it in
  the pipes), and the share with that wait counted in the loop (``+close``);
* the cell at rest (demo 0's cell as built, the run's seed) stepped bare for as many steps, in this
  run, and the recorded stage's steps/s as a fraction of it: not the same workload (no arm moves,
  other contacts), kept for comparison with earlier figures;
* ``learn``, ``evaluate``, ``report``: the `workbench` commands of the protocol, wall and CPU time
  (their library imports included: each is a new process).

The writer's (and the render process's) share of a core is its CPU seconds over the record
stage's wall seconds.

    .venv/bin/python bench/pipeline.py [--size quick|full] [--presets pick_insert amp_hmm] [--work DIR]
        [--render process|inline] [--stages record learn evaluate report]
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
from contextlib import contextmanager
from pathlib import Path


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

from workbench.apps import CONF_DIR  # noqa: E402
from workbench.cell import Cell  # noqa: E402
from workbench.experiment import experiments, record, register_configs  # noqa: E402
from workbench.record import recorder  # noqa: E402
from workbench.record.render import RenderProcess  # noqa: E402
from workbench.record.rundir import RunDir  # noqa: E402
from workbench.record.writer import Writer  # noqa: E402

WORKBENCH = str(Path(sys.executable).parent / "workbench")


def cpu() -> tuple[float, float]:
    """CPU seconds (user + system) of this process and of its finished children."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


class LoopClock:
    """Wall seconds of the demos' tick loops (each teacher's ``run``), of the ``Cell.step`` calls
    inside them and their number, of the ``Sampler.sample`` calls (every topic at its rate; with
    ``record.render=inline`` the cameras with a rate too) and ``Sampler.capture`` calls (the
    on-demand cameras a teacher reads) in them and, within the samples, of the waits for the render
    process (``RenderProcess.request``: the simulation LEAD frames ahead), of the writer's
    ``close_files`` after them, and
    the render processes' CPU seconds (read as each is shut down): wrappers installed by the
    bench, for the record stage only."""

    def __init__(self):
        self.loop = self.physics = self.sample = self.capture = self.wait = self.close = self.render_cpu = 0.0
        self.steps, self.inside = 0, False

    def _timed(self, fn, total: str, count: bool = False):
        """``fn`` adding its wall seconds to ``self.<total>`` when called inside a loop."""
        clock = self

        def timed(*args, **kwargs):
            if not clock.inside:
                return fn(*args, **kwargs)
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                setattr(clock, total, getattr(clock, total) + time.perf_counter() - t0)
                clock.steps += count
        return timed

    def _timed_teacher(self, make):
        clock = self

        def make_timed(cell, rng, stem):
            teacher = make(cell, rng, stem)
            run = teacher.run

            def run_timed(*args, **kwargs):
                clock.inside, t0 = True, time.perf_counter()
                try:
                    return run(*args, **kwargs)
                finally:
                    clock.loop += time.perf_counter() - t0
                    clock.inside = False
            teacher.run = run_timed
            return teacher
        return make_timed

    @contextmanager
    def installed(self):
        import psutil

        clock = self
        step, record_demo = Cell.step, recorder.record_demo
        sample, capture = recorder.Sampler.sample, recorder.Sampler.capture
        close_files, shutdown, request = Writer.close_files, RenderProcess.shutdown, RenderProcess.request

        def timed_demo(cfg, demo, stem, writer, teacher, *args, **kwargs):
            cell_cfg, make = teacher
            return record_demo(cfg, demo, stem, writer, (cell_cfg, clock._timed_teacher(make)), *args, **kwargs)

        def timed_close(writer):
            t0 = time.perf_counter()
            try:
                return close_files(writer)
            finally:
                clock.close += time.perf_counter() - t0

        def counted_shutdown(render):
            try:
                times = psutil.Process(render.proc.pid).cpu_times()
                clock.render_cpu += times.user + times.system
            except psutil.Error:
                pass
            return shutdown(render)

        Cell.step, recorder.record_demo = self._timed(step, "physics", count=True), timed_demo
        recorder.Sampler.sample, recorder.Sampler.capture = self._timed(sample, "sample"), self._timed(capture, "capture")
        Writer.close_files, RenderProcess.shutdown = timed_close, counted_shutdown
        RenderProcess.request = self._timed(request, "wait")
        try:
            yield self
        finally:
            Cell.step, recorder.record_demo = step, record_demo
            recorder.Sampler.sample, recorder.Sampler.capture = sample, capture
            Writer.close_files, RenderProcess.shutdown, RenderProcess.request = close_files, shutdown, request


def record_stage(args: list[str], run_dir: Path, render: str) -> dict:
    """The protocol's record stage in this process: wall, simulation, writer and render CPU,
    steps, the loop clock's figures."""
    overrides = [a for a in args[1:] if not a.startswith("hydra.")]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("config", overrides=overrides)
    if "jobs" in cfg:  # serial: the writer (and the render process) are then the only children
        cfg.jobs = 1
    cfg.record.rerun = True
    cfg.record.render = render
    RunDir(run_dir).write_config(OmegaConf.to_yaml(cfg, resolve=True))  # as Hydra writes it: what learn reads
    (own0, kids0), t0 = cpu(), time.perf_counter()
    with LoopClock().installed() as clock:
        run = record(cfg, run_dir)
    wall = time.perf_counter() - t0
    own1, kids1 = cpu()
    steps = sum(int(d.get("steps", 0)) for d in run["demos"])
    return {"wall": wall, "sim_cpu": own1 - own0, "writer_cpu": kids1 - kids0 - clock.render_cpu,
            "render_cpu": clock.render_cpu, "steps": steps, "sim_s": steps * float(cfg.physics.dt), "cfg": cfg,
            "loop": clock.loop, "loop_steps": clock.steps, "physics": clock.physics, "close": clock.close,
            "sample": clock.sample, "capture": clock.capture, "wait": clock.wait}


def at_rest_steps_per_s(cfg, steps: int) -> float:
    """Demo 0's cell as built (its config, the run's seed), at rest, stepped ``steps`` times, nothing else."""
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
    ap.add_argument("--bare-steps", type=int, default=3000, help="at most this many at-rest steps per cell")
    ap.add_argument("--render", choices=("process", "inline"), default="process",
                    help="record.render of the record stage (default: process, the config's default)")
    ap.add_argument("--stages", nargs="*", choices=("record", "learn", "evaluate", "report"),
                    help="stages to run (default: all; learn and later read what record made)")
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
            if args.stages and stage not in args.stages:
                continue
            if stage == "record":
                r = record_stage(cmd, run_dir, args.render)
                rest = at_rest_steps_per_s(r["cfg"], min(args.bare_steps, max(r["steps"], 1)))
                rows.append({"preset": preset, "stage": stage, "wall": r["wall"],
                             "cpu": r["sim_cpu"] + r["writer_cpu"] + r["render_cpu"], "sim_s": r["sim_s"],
                             "steps_per_s": r["steps"] / r["wall"], "at_rest_steps_per_s": rest,
                             "loop_steps_per_s": r["loop_steps"] / r["loop"],
                             "in_step_steps_per_s": r["loop_steps"] / r["physics"],
                             "physics_share": r["physics"] / r["loop"], "loop": r["loop"], "close": r["close"],
                             "physics_share_close": r["physics"] / (r["loop"] + r["close"]),
                             "sample_share": r["sample"] / r["loop"], "capture_share": r["capture"] / r["loop"],
                             "wait_share": r["wait"] / r["loop"],
                             "writer_share": r["writer_cpu"] / r["wall"], "render_share": r["render_cpu"] / r["wall"]})
            else:
                rows.append({"preset": preset, "stage": stage, **command_stage(cmd)})
            print(f"  {preset} {stage}: {rows[-1]['wall']:.1f} s", flush=True)
    print(f"\nbench/pipeline.py --size {args.size} --render {args.render}: wall and CPU seconds per stage; record "
          f"in this process (serial); loop = the demos' tick loops, bare = the same steps inside Cell.step "
          f"(share = bare time / loop time, the goal >= 0.8), close = waiting for the files after the loops "
          f"(+close: the share with that wait in the loop), "
          f"at rest = demo 0's cell as built stepped alone in this run; sample, capture: shares of the loop in "
          f"Sampler.sample and Sampler.capture (the rest of the loop: the teacher's own code), wait: the part of "
          f"sample waiting for the render process; writer, render: cores; "
          f"load {os.getloadavg()[0]:.1f}; work folder {work}")
    print(f"{'preset':20} {'stage':8} {'wall s':>6} {'CPU s':>6} {'sim s':>5} {'sim/wall':>8} {'steps/s':>7} "
          f"{'loop':>6} {'bare':>6} {'share':>5} {'close s':>7} {'+close':>6} {'sample':>6} {'wait':>5} {'capture':>7} "
          f"{'at rest':>7} "
          f"{'/rest':>5} {'writer':>6} {'render':>6}")
    for r in rows:
        line = f"{r['preset']:20} {r['stage']:8} {r['wall']:6.1f} {r['cpu']:6.1f}"
        if r["stage"] == "record":
            line += (f" {r['sim_s']:5.1f} {r['sim_s'] / r['wall']:8.2f} {r['steps_per_s']:7.0f} "
                     f"{r['loop_steps_per_s']:6.0f} {r['in_step_steps_per_s']:6.0f} {r['physics_share']:5.2f} "
                     f"{r['close']:7.1f} {r['physics_share_close']:6.2f} {r['sample_share']:6.2f} {r['wait_share']:5.2f} "
                     f"{r['capture_share']:7.2f} {r['at_rest_steps_per_s']:7.0f} "
                     f"{r['steps_per_s'] / r['at_rest_steps_per_s']:5.2f} {r['writer_share']:6.2f} "
                     f"{r['render_share']:6.2f}")
        print(line)
    total = sum(r["wall"] for r in rows)
    print(f"{'total':22} {'':9} {total:7.1f} {sum(r['cpu'] for r in rows):7.1f}")
    (work / "pipeline.json").write_text(json.dumps(rows, indent=1, default=float))


if __name__ == "__main__":
    main()
