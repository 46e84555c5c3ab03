"""Record demonstrations: step the cell, sample every topic at its rate, write both sinks.

The simulation thread only renders and snapshots; a writer process (``writer.py``) encodes images
and feeds the MCAP and Rerun sinks. Ctrl-C / SIGTERM stop the run cleanly: the demo in progress is
closed with ``outcome: interrupted`` and both files are finalized with every step recorded so far.
``record_takes`` records several demos (or evaluation runs) one after another, or ``jobs`` at once
in worker processes (``workbench.parallel``), each with its own writer.
"""

from __future__ import annotations

import multiprocessing.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from omegaconf import OmegaConf
from tqdm import tqdm

from workbench.cell import Cell
from workbench.cell.cell import check_physics
from workbench.cell.mirror import PoseState
from workbench.errors import ConfigError, DemoFailed, RecordingExists
from workbench.parallel import StopRequest, resolve_jobs, run_parallel, stop_between_steps
from workbench.record.manifest import build_manifest
from workbench.record.render import placeholder
from workbench.record.rundir import RunDir, ensure_new
from workbench.record.writer import Writer
from workbench.units import M_PER_UNIT, N_PER_UNIT, NM_PER_UNIT, NS_PER_S


def _period(rate: float, dt: float, key: str) -> int:
    if rate <= 0 or rate > 1.0 / dt + 1e-9:
        raise ConfigError(key, f"got {rate} Hz, expected 0 < rate <= {1.0 / dt:g} Hz (1 / physics.dt)")
    return max(1, int(round(1.0 / (rate * dt))))


def scene_payload(cell: Cell) -> list[dict]:
    """The /scene payload: every body's shapes in its own frame, in metres."""
    out = []
    for frame, shapes in cell.scene():
        prims = []
        for s in shapes:
            pose = dict(position=tuple(v * M_PER_UNIT for v in s.position), orientation=s.orientation,
                        color=s.color)
            if s.kind == "box":
                prims.append(dict(kind="box", size=tuple(2 * v * M_PER_UNIT for v in s.size), **pose))
            elif s.kind == "cylinder":
                prims.append(dict(kind="cylinder", radius=s.size[0] * M_PER_UNIT, length=s.size[1] * M_PER_UNIT,
                                  **pose))
            else:
                pts, tris = s.triangles()
                prims.append(dict(kind="mesh", vertices=pts * M_PER_UNIT, triangles=tris, **pose))
        out.append({"frame": frame, "primitives": prims})
    return out


RENDER = ("process", "inline")  # record.render


class Sampler:
    """Snapshots the cell into topic payloads, each at its own period (in physics steps).

    ``render="process"``: the cameras with a rate are rendered by the writer's render process
    (``Writer.open_render`` must have been given this cell's config and seed), which is sent the
    cell's ``PoseState`` at each frame due; ``inline``: here."""

    def __init__(self, cell: Cell, rates, writer: Writer, render: str = "inline"):
        if render not in RENDER:
            raise ConfigError("record.render", f"got {render!r}, expected {' or '.join(RENDER)}")
        self.cell, self.writer = cell, writer
        dt = cell.dt
        self.state_every = _period(rates.state, dt, "record.rates.state")
        self.wrench_every = _period(rates.wrench, dt, "record.rates.wrench")
        self.camera_every = {n: _period(c.cfg.rate, dt, f"cell.cameras.{n}.rate")
                             for n, c in cell.cameras.items() if c.cfg.rate != 0}  # rate 0: on demand
        self.pose_state = PoseState(cell) if render == "process" and self.camera_every else None

    def now(self) -> tuple[int, int]:
        step = self.cell.step_count
        return int(round(step * self.cell.dt * NS_PER_S)), step

    def emit(self, topic: str, payload) -> None:
        self.writer.put(topic, *self.now(), payload)

    def sample(self) -> None:
        cell, step = self.cell, self.cell.step_count
        if step == 0:
            self.emit("/scene", scene_payload(cell))
        if step % self.state_every == 0:
            self.emit("/tf", [(f, tuple(v * M_PER_UNIT for v in pos), tuple(q)) for f, pos, q in cell.frames()])
            self.emit("/joint_states", cell.joint_states())
            self.emit("/command", cell.commands())  # the setpoints in force during this step
            self.emit("/io", cell.io())
        if step % self.wrench_every == 0:
            for s in cell.sensors():
                for suffix, w in (("", s.raw), ("/filtered", s.filtered)):
                    payload = {k: float(v) * N_PER_UNIT for k, v in zip(("fx", "fy", "fz"), w[:3])}
                    payload |= {k: float(v) * NM_PER_UNIT for k, v in zip(("tx", "ty", "tz"), w[3:])}
                    payload["frame"] = s.frame  # the sensor (palm) frame on /tf
                    self.emit(f"/wrench/{s.name}{suffix}", payload)
        due = [name for name, every in self.camera_every.items() if step % every == 0]
        if due and self.pose_state is not None:
            self.writer.render(step, self.pose_state.read(), due)
            for name in due:
                self.emit(f"/camera/{name}/image", placeholder(name))
                self._calibration(name)
        else:
            for name in due:
                self._image(name)

    def _image(self, name: str) -> np.ndarray:
        cam = self.cell.cameras[name]
        if self.pose_state is not None and name in self.camera_every and cam.cfg.noise_std > 0:
            raise ConfigError(f"cell.cameras.{name}.noise_std", "a camera with a rate and noise is rendered in "
                              "the render process (record.render=process), its noise drawn there: captured "
                              "here too, its noise would differ from an inline recording's; expected "
                              "record.render=inline, or noise_std 0")
        image = cam.render(self.cell.lights)
        self.emit(f"/camera/{name}/image", {"image": image, "frame_id": f"camera/{name}",
                                            "format": cam.cfg.encoding, "quality": cam.cfg.jpeg_quality})
        self._calibration(name)
        return image

    def _calibration(self, name: str) -> None:
        cam = self.cell.cameras[name]
        P = np.c_[cam.K, np.zeros(3)]
        self.emit(f"/camera/{name}/calibration", {"frame_id": f"camera/{name}", "width": cam.width,
                                                  "height": cam.height, "K": cam.K.ravel().tolist(),
                                                  "P": P.ravel().tolist()})

    def capture(self, names=None) -> dict[str, np.ndarray]:
        """Render and record the on-demand cameras (rate 0), or ``names``, now; returns the images
        (a teacher's or a controller's vision works on exactly what is recorded)."""
        if names is None:
            names = [n for n, c in self.cell.cameras.items() if c.cfg.rate == 0]
        return {name: self._image(name) for name in names}

    def log(self, level: str, message: str) -> None:
        self.emit("/log", {"level": level, "message": message, "name": "workbench.record"})


def record_demo(cfg, demo: int, stem: Path, writer: Writer, teacher, progress=None,
                stop: StopRequest | None = None, live: str = "") -> dict:
    """Record one demonstration to ``stem``.mcap and ``stem``.rrd; returns its summary.

    ``teacher``: (cell config, factory ``make(cell, rng, stem)``) of the teacher, whose
    ``run(tick, phase, emit)`` returns the demo's result (``outcome`` success by default);
    ``live``: a Rerun gRPC URL the .rrd's stream also goes to."""
    seed = int(cfg.seed)
    config_yaml = OmegaConf.to_yaml(cfg, resolve=True)
    cell_cfg, make_teacher = teacher
    cell_seed = int(np.random.default_rng([seed, demo]).integers(2**31))
    cell = Cell(cfg.physics, cell_cfg, seed=cell_seed)
    try:
        # before the teacher runs: with record.render=process its PoseState lists the bodies as built
        sampler = Sampler(cell, cfg.record.rates, writer, cfg.record.render)
        teacher = make_teacher(cell, np.random.default_rng([seed, demo, 1]), stem)
        if hasattr(teacher, "capture"):  # a teacher that looks through on-demand cameras
            teacher.capture = sampler.capture
        specs = []
        if cfg.record.mcap:
            specs.append(dict(type="mcap", path=str(stem.with_suffix(".mcap")), config_yaml=config_yaml,
                              manifest=build_manifest(config_yaml, seed, demo, cfg.name),
                              chunk_size=cfg.record.chunk_size))
        if cfg.record.rerun:
            specs.append(dict(type="rerun", path=str(stem.with_suffix(".rrd")),
                              recording_id=f"{cfg.name}-seed{seed}-demo{demo}", cameras=list(cell.cameras),
                              sensors=[s.name for s in cell.sensors()], live=live,
                              compact=bool(cfg.record.rerun_compact)))
        for spec in specs:
            ensure_new(spec["path"])  # the sinks open them exclusively, too
        writer.open(specs)
        if sampler.pose_state is not None:
            writer.open_render(cfg.physics, cell_cfg, cell_seed)
        outcome, result = "success", {}
        try:
            sampler.emit("/events", {"event": "demo_start", "demo": demo, "seed": seed})
            sampler.log("INFO", f"demo {demo} (seed {seed}) started")
            sampler.sample()

            def tick():
                cell.step()
                sampler.sample()
                if stop is not None:
                    stop.check()

            def phase(name):
                sampler.emit("/events", {"event": "phase", "phase": name, "demo": demo})
                if progress is not None:
                    progress.set_postfix(demo=demo, phase=name)

            result = dict(teacher.run(tick, phase, sampler.emit))
            outcome = result.pop("outcome", "success")
        except DemoFailed as exc:
            outcome = "failed"
            sampler.log("ERROR", str(exc))
        except BaseException as exc:  # Ctrl-C, SIGTERM, a cluster's time limit, a bug: finalize, re-raise
            outcome = "interrupted" if isinstance(exc, (KeyboardInterrupt, SystemExit)) else "error"
            if outcome == "error":
                sampler.log("ERROR", f"{type(exc).__name__}: {exc}")
            raise
        finally:
            # no nulls on /events (Foxglove's JSON Schema parser has no null type): a None result
            # field is left out of the event; the run's summary keeps it
            sampler.emit("/events", {"event": "demo_end", "demo": demo, "outcome": outcome,
                                     **{k: v for k, v in result.items() if v is not None}})
            sampler.log("INFO", f"demo {demo} ended: {outcome}")
            writer.close_files()
    finally:
        cell.close()
    return {"demo": demo, "outcome": outcome, "steps": cell.step_count, **result,
            "mcap": str(stem.with_suffix(".mcap")) if cfg.record.mcap else None,
            "rrd": str(stem.with_suffix(".rrd")) if cfg.record.rerun else None}


def check_run(cfg) -> None:
    """ConfigError unless a run of ``cfg`` can start (checked before its folder exists, and again here)."""
    if cfg.demos < 1:
        raise ConfigError("demos", f"got {cfg.demos}, expected >= 1")
    check_physics(cfg.physics)


@dataclass(frozen=True)
class Take:
    """One recording to make: ``record_demo``'s config, demo number, file stem and teacher."""

    cfg: Any
    demo: int
    stem: Path
    teacher: tuple  # (cell config, teacher factory), as ``Experiment.teacher`` returns it


_worker_writer: Writer | None = None  # a worker process's own writer, for every take it records


def _record_take(take: Take, stop: StopRequest) -> dict:
    """One take in a worker process, through the worker's writer process (started with its first
    take, shut down when the worker exits)."""
    global _worker_writer
    writer = Writer(take.cfg.record.queue_size) if _worker_writer is None else _worker_writer.renewed()
    if writer is not _worker_writer:
        _worker_writer = writer
        multiprocessing.util.Finalize(_worker_writer, _worker_writer.shutdown, exitpriority=10)
    return record_demo(take.cfg, take.demo, take.stem, _worker_writer, take.teacher, stop=stop)


def record_takes(takes: Sequence[Take], jobs: int, desc: str, unit: str = "demo",
                 done: Callable[[int, dict], None] | None = None) -> list[dict]:
    """Record every take; their summaries in order. ``jobs`` (0 = the cores available) takes at a
    time, in as many worker processes, each with a writer process of its own, or with ``jobs=1``
    one after another in this process through one writer; the files and summaries are the same
    either way (each take's random streams derive from its config's seed and demo number only).

    ``done(i, summary)`` is called as each take ends. Ctrl-C / SIGTERM: every take in progress
    ends between physics steps with its files finalized, no further take starts, then
    KeyboardInterrupt; an error in a take lets the others in progress end, then is raised
    naming the take's demo."""
    if not takes:
        return []
    jobs = resolve_jobs(jobs, len(takes))
    if jobs > 1:
        return run_parallel(_record_take, takes, jobs, desc, unit, label=lambda i: f"demo {takes[i].demo}",
                            done=done)
    out = []
    writer = Writer(takes[0].cfg.record.queue_size)
    with stop_between_steps() as stop:
        progress = tqdm(takes, desc=desc, unit=unit)
        try:
            for i, take in enumerate(progress):
                stop.check()
                writer = writer.renewed()
                try:
                    summary = record_demo(take.cfg, take.demo, take.stem, writer, take.teacher, progress, stop)
                except Exception as exc:
                    exc.add_note(f"in demo {take.demo}")
                    raise
                out.append(summary)
                if done is not None:
                    done(i, summary)
            stop.check()
        finally:
            progress.close()
            writer.shutdown()
    return out


def record_run(cfg, out_dir: Path, teacher_for, done: Callable[[int, dict], None] | None = None) -> dict:
    """Record ``cfg.demos`` demonstrations into ``out_dir`` (``cfg.jobs`` at a time); writes
    ``run.json`` as each ends (its demos in demo order, the same as a serial run's).
    ``teacher_for(demo)``: the (cell config, teacher factory) of demonstration ``demo``;
    ``done(i, summary)``: called after run.json lists take i (bench/soak.py measures there)."""
    check_run(cfg)
    run_dir = RunDir(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    run = {"experiment": cfg.name, "seed": int(cfg.seed), "demos": []}
    ensure_new(run_dir.summary_file)  # another run's folder: refused before anything is recorded
    takes = [Take(cfg, demo, run_dir.demo_stem(demo), teacher_for(demo)) for demo in range(cfg.demos)]
    claimed = []

    def save() -> None:
        """run.json: created exclusively by the first write (as a demo ends), then replaced."""
        if claimed:
            run_dir.write_summary(run)
        else:
            run_dir.claim_summary(run)
            claimed.append(True)

    def ended(i: int, summary: dict) -> None:
        run["demos"] = sorted([*run["demos"], summary], key=lambda d: d["demo"])
        save()
        if done is not None:
            done(i, summary)

    try:
        record_takes(takes, int(cfg.jobs), f"record {cfg.name}", "demo", ended)
    except BaseException as exc:
        run["interrupted"] = True
        if not isinstance(exc, KeyboardInterrupt):  # where: the first note ("in demo 2 ...")
            where = getattr(exc, "__notes__", [])[:1]
            run["error"] = f"{type(exc).__name__}: {exc}" + "".join(f" ({n})" for n in where)
        if claimed or not isinstance(exc, RecordingExists):  # not over another run's files
            try:
                save()
            except RecordingExists:  # another run's run.json appeared: it is left as it is
                pass
            except OSError as write_error:  # a full disk: run.json keeps the demonstrations it listed
                exc.add_note(f"run.json was not updated ({write_error})")
        raise
    return run
