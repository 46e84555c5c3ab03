"""The writer process: receives sample batches over a pipe, encodes images, feeds the sinks.

Kept apart from the recorder so the spawned child imports only what writing needs.
"""

from __future__ import annotations

import multiprocessing as mp
import queue
import signal
import threading
import traceback
from contextlib import contextmanager

import cv2
import numpy as np

from workbench.record.mcap_sink import McapSink
from workbench.record.rerun_sink import RerunSink


def encode_image(image: np.ndarray, encoding: str, quality: int) -> bytes:
    bgr = np.ascontiguousarray(image[:, :, ::-1])
    params = [cv2.IMWRITE_JPEG_QUALITY, quality] if encoding == "jpeg" else []
    ok, buf = cv2.imencode(".jpg" if encoding == "jpeg" else ".png", bgr, params)
    if not ok:
        raise RuntimeError(f"could not encode a {image.shape} image as {encoding}")
    return buf.tobytes()


def _open_sink(spec: dict):
    spec = dict(spec)
    kind = spec.pop("type")
    return McapSink(**spec) if kind == "mcap" else RerunSink(**spec)


def _drain(conn, inbox: queue.Queue) -> None:
    """Writer-side reader thread: empties the pipe at once, so the simulation's sends return as
    soon as the bytes are copied. EOF (the recorder died) becomes a final close."""
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            inbox.put(("close",))
            inbox.put(("exit",))
            return
        inbox.put(msg)
        if msg[0] == "exit":
            return


def _writer_main(conn, outbox, queue_size: int) -> None:
    """The writer process: opens sinks, encodes images, writes samples, closes on request.

    It ignores SIGINT/SIGTERM (the parent decides when a recording ends) and closes its files
    cleanly if the parent dies (its end of the pipe then reads EOF)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    inbox: queue.Queue = queue.Queue(maxsize=queue_size)  # full -> the pipe fills -> the sim waits
    threading.Thread(target=_drain, args=(conn, inbox), daemon=True).start()
    outbox.put(("ready", None))
    sinks: list = []
    while True:
        msg = inbox.get()
        try:
            if msg[0] == "open":
                sinks = [_open_sink(spec) for spec in msg[1]]
            elif msg[0] == "data":
                for topic, t_ns, step, payload in msg[1]:
                    if isinstance(payload, dict) and "image" in payload:
                        payload = {"frame_id": payload["frame_id"], "format": payload["format"],
                                   "data": encode_image(payload["image"], payload["format"], payload["quality"])}
                    for sink in sinks:
                        sink.write(topic, t_ns, step, payload)
            elif msg[0] == "close":
                for sink in sinks:
                    sink.close()
                sinks = []
                outbox.put(("closed", None))
            elif msg[0] == "exit":
                return
        except BaseException:  # noqa: BLE001 - reported to the parent, which raises it
            for sink in sinks:
                try:
                    sink.close()
                except BaseException:  # noqa: BLE001
                    pass
            sinks = []
            outbox.put(("error", traceback.format_exc()))


class Writer:
    """Feeds the sinks from a separate process, so encoding and writing run beside the
    simulation instead of competing with it for the GIL. Samples go over a pipe in batches,
    sent from the simulation thread itself: a queue's feeder thread would contend for the GIL
    with PyBullet calls that hold it (measured: ~10 % of the loop)."""

    MAX_BACKLOG = 256  # batches held back while the writer starts (~4 s of simulation, ~20 MB)

    def __init__(self, queue_size: int, batch: int = 64):
        ctx = mp.get_context("spawn")
        receiver, self.conn = ctx.Pipe(duplex=False)
        self.outbox = ctx.Queue()
        self.proc = ctx.Process(target=_writer_main, args=(receiver, self.outbox, queue_size), daemon=True,
                                name="workbench-writer")
        with _spawn_start_method():
            self.proc.start()
        receiver.close()  # the child holds the only read end: its EOF means we are gone
        self.batch_size, self.batch = batch, []
        # until the child has started (~1 s of imports) messages wait here, so the simulation
        # does not stall on a full pipe
        self.ready, self.backlog = False, []

    def open(self, sink_specs: list[dict]) -> None:
        self._send(("open", sink_specs))

    def _send(self, msg) -> None:
        if not self.ready:
            self.backlog.append(msg)
            self._check()
            if not self.ready and len(self.backlog) < self.MAX_BACKLOG:
                return
            self.wait_ready()
            msg = None
        try:
            for pending in self.backlog + ([msg] if msg is not None else []):
                self.conn.send(pending)
            self.backlog = []
        except (BrokenPipeError, ConnectionResetError, OSError):
            self._check()
            raise RuntimeError(f"the recording writer died (exit code {self.proc.exitcode})") from None

    def wait_ready(self) -> None:
        while not self.ready:
            try:
                self._handle(*self.outbox.get(timeout=1.0))
            except queue.Empty:
                self._check_alive()

    def _check_alive(self) -> None:
        if not self.proc.is_alive():
            self._check()
            raise RuntimeError(f"the recording writer died (exit code {self.proc.exitcode})")

    def put(self, topic: str, t_ns: int, step: int, payload) -> None:
        self.batch.append((topic, t_ns, step, payload))
        if len(self.batch) >= self.batch_size:
            self.flush()

    def flush(self) -> None:
        if self.batch:
            self._send(("data", self.batch))
            self.batch = []
        self._check()

    def _check(self) -> None:
        while True:
            try:
                self._handle(*self.outbox.get_nowait())
            except queue.Empty:
                return

    def _handle(self, kind: str, detail) -> str:
        if kind == "error":
            raise RuntimeError(f"the recording writer failed:\n{detail}")
        if kind == "ready":
            self.ready = True
        return kind

    def close_files(self) -> None:
        """Write what is buffered and finalize the files; returns once they are complete."""
        self.flush()
        self.wait_ready()  # a demo shorter than the writer's start-up: its backlog goes with the close
        self._send(("close",))
        while True:
            try:
                if self._handle(*self.outbox.get(timeout=1.0)) == "closed":
                    return
            except queue.Empty:
                self._check_alive()

    def shutdown(self) -> None:
        if self.proc.is_alive():
            try:
                self.wait_ready()
                self._send(("exit",))
            except (OSError, RuntimeError):
                pass
            self.proc.join(timeout=30)
        self.conn.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.shutdown()


@contextmanager
def _spawn_start_method():
    """A spawned child inherits the parent's *global* start method; inside a joblib (loky) worker
    that is 'loky', which the child cannot resolve. Present 'spawn' while starting the writer."""
    current = mp.get_start_method(allow_none=True)
    if current in (None, "fork", "spawn", "forkserver"):
        yield
        return
    mp.set_start_method("spawn", force=True)
    try:
        yield
    finally:
        mp.set_start_method(current, force=True)


