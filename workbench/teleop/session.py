"""A teleoperation session: the operator's keys, one at a time, start, drive and end demonstrations,
each recorded by the same recorder as a scripted one (``record_demo``), plus the keys on
``/teleop/input``. The keys come from a queue: the console puts what is typed, a replay what a
recording or key script holds. The cell runs only inside an operation, so the same keys on the
same config and seed give the same demonstration, however fast they come.

The run directory is a recorded run like `workbench record`'s (``workbench.record.rundir.RunDir``):
``demo_NNN.mcap/.rrd``, ``run.json`` (written after every demonstration) and what the operator
writes beside them (the teach pendant's ``scripts/demo_NNN.amp``). A discarded demonstration's files
move to ``discarded/`` and its number is used again.

What is the experiment's (its keys, operator, labels, start) comes in its ``TeleopKit``
(``workbench.experiment``), which the app passes in.
"""

from __future__ import annotations

import queue
import shutil
import threading
from pathlib import Path

from workbench.errors import DemoFailed, RecordingError
from workbench.record.reader import Recording
from workbench.record.recorder import record_demo
from workbench.record.rundir import RunDir
from workbench.record.writer import Writer
from workbench.teleop.keys import keymap, read_key_script
from workbench.teleop.operator import Layout, Selection

END = None  # the end of the input: the console closed, or a replay ran out
INPUT = "/teleop/input"


class Discarded(DemoFailed):
    pass


class TeleopTeacher:
    """The teacher ``record_demo`` runs: the operator, through the session's keys."""

    capture = None  # set by the recorder: renders and records the on-demand cameras

    def __init__(self, session: "TeleopSession", cell, rng, stem: Path):
        self.session, self.cell, self.stem = session, cell, stem
        cfg = session.cfg
        session.kit.prepare(cell, cfg, rng)  # e.g. the start pose a scripted demonstration has

    def run(self, tick, phase, emit) -> dict:
        s = self.session
        s.selection.attention, s.selection.skill = [], ""  # each demonstration sets them from its start
        operator = s.operator_for(self.cell, tick, emit, self.stem)
        operator.capture = self.capture
        emit(INPUT, {"index": 0, "key": "n", "command": "start", "selection": s.selection.as_dict()})
        phase("teleop")
        s.operator = operator
        s.publish("demonstration started")
        try:
            outcome = self._operate(operator, emit)
        finally:
            s.last_demo_status = operator.status()
            summary = operator.finish()
            s.operator = None
        return {"inserted": True, "finished_by": outcome, **summary}  # the operator's word: success

    def _operate(self, operator, emit) -> str:
        s, index = self.session, 0
        while True:
            key = s.next_key()
            command = s.command(key)
            index += 1
            emit(INPUT, {"index": index, "key": key or "", "command": command})
            # an ending key counts as processed once the demonstration is saved (TeleopSession._record)
            s.ending = command in ("finish", "discard", "quit")
            if command == "finish":
                return "operator"
            if command == "discard":
                raise Discarded("discarded by the operator")
            if command == "quit":
                raise KeyboardInterrupt("the operator quit")
            try:
                if command == "help" or s.selection.select(command, s.layout, s.steps):
                    message = ""
                elif command == "start":
                    message = "a demonstration is under way: finish (enter) or discard (delete) it first"
                else:
                    message = operator.operate(command)
                if message:
                    emit("/log", {"level": "WARNING", "message": message, "name": "workbench.teleop"})
                s.publish(message)
            finally:
                s.processed()


class TeleopSession:
    def __init__(self, cfg, out_dir: Path, kit, first_demo: int = 0, selection: Selection | None = None,
                 live: str = ""):
        """``kit``: the experiment's TeleopKit (``Experiment.teleop()`` of ``cfg.demo.name``'s experiment)."""
        self.cfg, self.out_dir, self.kit, self.live = cfg, Path(out_dir), kit, live
        self.run_dir = RunDir(out_dir)
        self.kind = kit.kind
        self.layout = Layout.of(kit, cfg.cell)
        self.steps = min(len(cfg.teleop.steps_mm), len(cfg.teleop.steps_deg))
        self.selection = (selection or Selection(step=cfg.teleop.step)).fit(self.layout, self.steps)
        self.keys = keymap(kit)
        self.inputs: queue.Queue = queue.Queue()
        self.demo, self.operator = first_demo, None
        self.last_demo_status: dict = {}  # the operator's status as the last demonstration ended
        self.ending = False  # the key that ends the demonstration under way is not yet processed
        self.run_info = {"experiment": cfg.name, "seed": int(cfg.seed), "teleop": self.kind, "demos": []}
        self._lock, self._status = threading.Lock(), {}
        self.publish("press n to start a demonstration")

    # -- input ------------------------------------------------------------------------------------
    def put(self, key: str | None) -> None:
        self.inputs.put(key)

    def next_key(self) -> str | None:
        return self.inputs.get()

    def processed(self) -> None:
        self.inputs.task_done()

    def command(self, key: str | None) -> str:
        return "quit" if key is END else self.keys[key].command

    # -- status (the console reads it from another thread) ---------------------------------------
    def publish(self, message: str = "") -> None:
        status = {"kind": self.kind, "demo": self.demo, "recording": self.operator is not None,
                  "run_dir": str(self.out_dir), "selection": self.selection.as_dict(), "message": message,
                  "saved": len(self.run_info["demos"]), "step": self.step_text()}
        if self.operator is not None:
            status |= self.operator.status()
        with self._lock:
            self._status = status

    def status(self) -> dict:
        with self._lock:
            return dict(self._status)

    def step_text(self) -> str:
        value = self.selection.step_size(self.layout, self.cfg.teleop)
        if self.selection.revolute(self.layout):
            return f"{value:g} deg"
        return f"{value * 1e3:g} µm" if value < 1 else f"{value:g} mm"

    # -- demonstrations ---------------------------------------------------------------------------
    def operator_for(self, cell, tick, emit, stem: Path):
        return self.kit.operator(cell, self.cfg, self.layout, self.selection, tick, emit, stem)

    def __enter__(self) -> "TeleopSession":
        """Start the writer process (before a console takes over the terminal's file descriptors)."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.writer = Writer(self.cfg.record.queue_size)
        # until the writer has started it holds messages back, and in stepping mode nothing more is
        # sent while the operator thinks: wait, so a demonstration's files open as it starts
        self.writer.wait_ready()
        return self

    def __exit__(self, *exc) -> None:
        self.writer.shutdown()

    def run(self) -> dict:
        """Take keys until quit or the end of the input; returns the run summary (run.json)."""
        while True:
            key = self.next_key()
            command = self.command(key)
            if command == "start":
                self.processed()
                if not self._record(self.writer):
                    break
                continue
            self.processed()
            if command == "quit":
                break
            if command != "help" and not self.selection.select(command, self.layout, self.steps):
                self.publish("press n to start a demonstration first")
                continue
            self.publish()
        self.publish("session ended")
        return self.run_info

    def _record(self, writer) -> bool:
        """One demonstration; False once the operator quit (or the input ended) during it."""
        stem = self.run_dir.demo_stem(self.demo)
        teacher = (self.cfg.cell, lambda cell, rng, stem: TeleopTeacher(self, cell, rng, stem))
        try:
            summary = record_demo(self.cfg, self.demo, stem, writer, teacher=teacher, live=self.live)
        except BaseException as exc:  # quit, Ctrl-C, a crash: the files are complete up to here
            interrupted = isinstance(exc, KeyboardInterrupt)
            self._save({"demo": self.demo, "outcome": "interrupted" if interrupted else "error",
                        "mcap": str(stem.with_suffix(".mcap")), "rrd": str(stem.with_suffix(".rrd"))}, interrupted=True)
            self.publish(f"demonstration {self.demo - 1} kept as interrupted")
            self._ended()
            if not interrupted:
                raise
            return False
        if summary["outcome"] == "failed":  # discarded
            self._discard(stem)
            self.publish(f"demonstration {self.demo} discarded")
        else:
            self._save(summary)
            self.publish(f"demonstration {self.demo - 1} saved: {summary['mcap']}")
        self._ended()
        return True

    def _ended(self) -> None:
        if self.ending:
            self.ending = False
            self.processed()

    def _save(self, summary: dict, interrupted: bool = False) -> None:
        self.run_info["demos"].append(summary)
        if interrupted:
            self.run_info["interrupted"] = True
        self.run_dir.write_summary(self.run_info)
        self.demo += 1

    def _discard(self, stem: Path) -> None:
        bin_dir = self.run_dir.discarded
        bin_dir.mkdir(exist_ok=True)
        n = sum(1 for _ in bin_dir.glob(f"{stem.name}_*.mcap"))
        for path in [stem.with_suffix(".mcap"), stem.with_suffix(".rrd"), self.run_dir.script(stem.name)]:
            if path.exists():
                shutil.move(str(path), bin_dir / f"{stem.name}_{n}{path.suffix}")


def replay_source(path, kit) -> dict:
    """The keys to feed back: a recording's ``/teleop/input`` (with the selection it started with,
    its demo number and its recorded config) or a key script's (for ``kit``'s keys)."""
    path = Path(path)
    if path.suffix != ".mcap":
        return {"keys": read_key_script(path, kit), "selection": None, "demo": 0, "config": None}
    with Recording.open(path) as rec:
        if INPUT not in rec.topics:
            raise RecordingError(f"{path}: no {INPUT} messages; expected a recording of `workbench teleop`")
        messages = [m.payload for m in rec.messages(INPUT)]
        demo = next(int(e["demo"]) for e in rec.event_list() if e.get("event") == "demo_start")
        config = rec.attachment("config.yaml").decode()
    start = messages[0]
    keys = ["n"] + [m["key"] for m in messages[1:] if m["key"]]
    return {"keys": keys, "selection": Selection(**start["selection"]), "demo": demo, "config": config}
