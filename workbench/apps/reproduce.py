"""`workbench reproduce [size=quick|full] [presets=[...]] [jobs=N]`: every experiment end to end.

Each experiment's protocols (``Experiment.protocols``) name a preset, its stages (record, learn,
evaluate, report) and each stage's overrides at the two sizes: ``quick`` (`make demo`: every
experiment at a reduced size) and ``full`` (`make reproduce`: the papers' protocols). A preset's
stages run one after another as the `workbench` commands a user would type (shown, with their
logs in the run folder); ``jobs`` presets run at once, the costliest (``Protocol.cost``) first. Prints each stage's wall time as it ends,
then a table of them and where the reports are."""

from __future__ import annotations

import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path


from workbench.apps import hydra_app
from workbench.errors import ConfigError
from workbench.experiment import Protocol, experiments, register_configs
from workbench.jobserver import JobServer
from workbench.parallel import cores, resolve_jobs
from workbench.record.rundir import RunDir, claim_dir

register_configs()
SIZES = ("quick", "full")


@dataclass
class Stage:
    preset: str
    stage: str
    args: list[str]  # of `workbench`
    log: Path
    seconds: float = 0.0
    status: str = "pending"  # pending | ok | failed (exit code) | skipped


@dataclass
class Chain:
    """One preset's stages, run in order; a failed stage skips the rest."""

    protocol: Protocol
    run_dir: Path
    stages: list[Stage] = field(default_factory=list)


PARALLEL_STAGES = ("record", "evaluate")  # the stages whose units (demos, evaluation runs) take `jobs=`


def plan(protocols: list[Protocol], size: str, recordings_dir: Path, reports_dir: Path, stamp: str,
         stage_jobs: int = 0) -> list[Chain]:
    """Each preset's stages, in a run folder claimed for it (``reproduce_<size>_<stamp>``, or with a
    ``-N`` suffix where another run took that name: ``claim_dir``); ``stage_jobs`` > 0: the
    ``jobs=`` of its record and evaluate stages (at most: beyond their first unit, they run as many
    as the jobserver has cores free)."""
    chains = []
    for protocol in protocols:
        run_dir = Path(claim_dir(recordings_dir / protocol.preset / f"reproduce_{size}_{stamp}"))
        chain = Chain(protocol, run_dir)
        for stage, args in protocol.commands(size, run_dir, reports_dir):
            if stage_jobs and stage in PARALLEL_STAGES:
                args = [*args, f"jobs={stage_jobs}"]
            chain.stages.append(Stage(protocol.preset, stage, args, run_dir / f"{stage}.log"))
        chains.append(chain)
    return chains


def launcher() -> list[str]:
    """How to start `workbench`: the console script beside this Python, else its module."""
    script = Path(sys.executable).with_name("workbench")
    return [str(script)] if script.exists() else [sys.executable, "-m", "workbench.cli"]


class Running:
    """The stage processes running now. ``stop`` (reproduce's SIGTERM, SIGINT) starts no further
    stage; a SIGTERM goes on to the running ones, which finalize their files and end (a Ctrl-C
    reaches them from the terminal itself)."""

    def __init__(self):
        self.lock, self.procs, self.signal = threading.Lock(), set(), None

    def start(self, args: list[str], **popen) -> subprocess.Popen | None:
        with self.lock:
            if self.signal is not None:
                return None
            proc = subprocess.Popen(args, **popen)
            self.procs.add(proc)
            return proc

    def wait(self, proc: subprocess.Popen) -> int:
        code = proc.wait()
        with self.lock:
            self.procs.discard(proc)
        return code

    def stop(self, signum: int, frame=None) -> None:
        with self.lock:
            self.signal = signum
            if signum == signal.SIGTERM:
                for proc in self.procs:
                    proc.send_signal(signum)


def run_chain(chain: Chain, workbench: list[str], lock: threading.Lock, server: JobServer,
              running: Running | None = None) -> None:
    running = running or Running()
    chain.run_dir.mkdir(parents=True, exist_ok=True)
    for i, stage in enumerate(chain.stages):
        t0 = time.perf_counter()
        with open(stage.log, "w") as log:
            proc = running.start([*workbench, *stage.args], stdout=log, stderr=subprocess.STDOUT,
                                 env=server.env(), pass_fds=server.fds)
            if proc is None:  # reproduce was stopped
                for rest in chain.stages[i:]:
                    rest.status = "skipped"
                return
            code = running.wait(proc)
        stage.seconds = time.perf_counter() - t0
        stage.status = "ok" if code == 0 else f"failed ({code})"
        with lock:
            print(f"[{stage.seconds:7.1f} s] {stage.preset} {stage.stage}: {stage.status}"
                  + ("" if code == 0 else f"; see {stage.log}"), flush=True)
        if code != 0:
            for rest in chain.stages[i + 1:]:
                rest.status = "skipped"
            return


def table(chains: list[Chain], wall: float) -> str:
    lines = ["| preset | stage | wall s | status |", "|---|---|---|---|"]
    for chain in chains:
        for s in chain.stages:
            lines.append(f"| {s.preset} | {s.stage} | {s.seconds:.1f} | {s.status} |")
    lines.append(f"| (all) | | {wall:.1f} | |")
    return "\n".join(lines)


def select(presets: list[str]) -> list[Protocol]:
    every = {p.preset: p for exp in experiments().values() for p in exp.protocols()}
    unknown = [p for p in presets if p not in every]
    if unknown:
        raise ConfigError("presets", f"no protocol for {', '.join(unknown)}; expected some of: {', '.join(every)}")
    return [every[p] for p in presets] if presets else list(every.values())


@hydra_app("reproduce")
def main(cfg) -> None:
    if cfg.size not in SIZES:
        raise ConfigError("size", f"got {cfg.size!r}, expected one of: {', '.join(SIZES)}")
    protocols = select(list(cfg.presets))
    jobs = resolve_jobs(cfg.jobs, len(protocols))
    # the cores shared by the stages that run at once (workbench.jobserver): each has one, the rest
    # are free in the pipe, and a preset that ends frees its own; a stage runs at most them all
    n_cores = cores()
    chains = plan(protocols, cfg.size, Path(cfg.recordings_dir), Path(cfg.reports_dir),
                  datetime.now().strftime("%Y-%m-%d_%H-%M-%S"), n_cores)
    print(f"reproduce, size {cfg.size}: {len(chains)} presets, {jobs} at once, sharing {n_cores} "
          f"core{'s' if n_cores > 1 else ''} for their demos and evaluation runs")
    for chain in chains:
        for stage in chain.stages:
            print(f"  workbench {' '.join(stage.args)}")
    lock, t0, running = threading.Lock(), time.perf_counter(), Running()
    unstarted = [len(chains)]
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, running.stop)

    def lane(chain: Chain, server: JobServer) -> None:
        with lock:
            unstarted[0] -= 1
        run_chain(chain, launcher(), lock, server, running)
        with lock:
            if unstarted[0] == 0:  # this lane has nothing left to run: its core to the others
                server.give()

    with JobServer(free=max(0, n_cores - jobs)) as server, \
            ThreadPoolExecutor(max_workers=jobs) as pool:  # the costliest first: the last to end ends sooner
        by_cost = sorted(chains, key=lambda c: -c.protocol.cost)
        for future in [pool.submit(lane, chain, server) for chain in by_cost]:
            future.result()
    wall = time.perf_counter() - t0
    print(f"\n{table(chains, wall)}\n")
    print("reports:")
    for chain in chains:
        report = next((s for s in chain.stages if s.stage == "report"), None)
        if report is not None and report.status == "ok":
            print(f"  {Path(cfg.reports_dir) / chain.protocol.name / RunDir(chain.run_dir).report_folder / 'index.html'}")
    if running.signal is not None:
        print(f"stopped by signal {running.signal}: the stages running then finalized their files; "
              "the rest were skipped", file=sys.stderr)
        raise SystemExit(128 + running.signal)
    if any(s.status != "ok" for chain in chains for s in chain.stages):
        raise SystemExit(1)


if __name__ == "__main__":
    main()
