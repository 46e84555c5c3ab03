"""The writer process: receives sample batches over a pipe, encodes images, feeds the sinks.

Kept apart from the recorder so the spawned child imports only what writing needs.
"""

from __future__ import annotations

import errno
import multiprocessing as mp
import multiprocessing.connection as mp_connection
import os
import queue
import signal
import threading
import traceback
from pathlib import Path

import cv2
import numpy as np

from workbench.errors import RecordingError
from workbench.record.children import drain, ended_how, start_child
from workbench.record.mcap_sink import McapSink
from workbench.record.render import RENDERED, RenderedImages, RenderProcess, portable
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


def _rss() -> int:
    """This process's resident memory in bytes (0 where /proc is not there to tell)."""
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _writer_main(conn, replies, images, queue_size: int) -> None:
    """The writer process: opens sinks, encodes images, writes samples, closes on request; an
    image the render process makes (``render.py``) is taken from ``images`` where its place is.

    It ignores SIGINT/SIGTERM (the parent decides when a recording ends) and closes its files
    cleanly if the parent dies (its end of the pipe then reads EOF). A file that cannot be written
    (a full disk) is abandoned as it is, its complete chunks kept for `workbench recover`, and the
    error goes to the parent with the file's name."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    inbox: queue.Queue = queue.Queue(maxsize=queue_size)  # full -> the pipe fills -> the sim waits
    # EOF (the recorder died) becomes a final close
    threading.Thread(target=drain, args=(conn, inbox, [("close",), ("exit",)]), daemon=True).start()
    rendered = RenderedImages(images)
    replies.send(("ready", None))
    sinks: list = []
    while True:
        msg = inbox.get()
        try:
            if msg[0] == "open":
                sinks = [_open_sink(spec) for spec in msg[1]]
            elif msg[0] == "data":
                for topic, t_ns, step, payload in msg[1]:
                    if isinstance(payload, dict) and RENDERED in payload:
                        payload = rendered.take(payload[RENDERED], step)
                        if payload is None:  # the render process died: the simulation says so
                            continue
                    elif isinstance(payload, dict) and "image" in payload:
                        payload = {"frame_id": payload["frame_id"], "format": payload["format"],
                                   "data": encode_image(payload["image"], payload["format"], payload["quality"])}
                    for sink in sinks:
                        sink.write(topic, t_ns, step, payload)
            elif msg[0] == "close":
                for sink in sinks:
                    sink.close()
                sinks = []
                replies.send(("closed", _rss()))
            elif msg[0] == "exit":
                return
        except OSError as exc:  # the disk is full or gone: finishing would only tear the file's end
            for sink in sinks:
                sink.abandon()
            sinks = []
            replies.send(("oserror", {"errno": exc.errno, "strerror": exc.strerror or str(exc),
                                      "filename": exc.filename, "traceback": traceback.format_exc()}))
        except BaseException:  # noqa: BLE001 - reported to the parent, which raises it
            for sink in sinks:
                try:
                    sink.close()
                except BaseException:  # noqa: BLE001
                    sink.abandon()
            sinks = []
            replies.send(("error", traceback.format_exc()))


class Writer:
    """Feeds the sinks from a separate process, so encoding and writing run beside the
    simulation instead of competing with it for the GIL. Samples go over a pipe in batches,
    sent from the simulation thread itself: a queue's feeder thread would contend for the GIL
    with PyBullet calls that hold it (measured: ~10 % of the loop). The writer's replies come
    back over a second pipe, waited on together with the process's sentinel, so a writer that
    dies is noticed at once (the next batch, or any wait) and never waited for.

    A failure (the writer died, a file could not be written) is a ``RecordingError`` naming the
    writer and the files' folder; it is kept, later samples are dropped and ``close_files``
    raises it again, so a demonstration's own clean-up cannot hide it.

    The cameras with a rate can be rendered in a render process (``open_render``, ``render``:
    ``render.py``), started with the first recording that asks, whose images go straight to the
    writer process. If it dies, the next ``render`` raises a ``RecordingError`` naming it, and
    ``close_files`` still finalizes the files (every sample but the missing images), then
    raises it again."""

    MAX_BACKLOG = 256  # batches held back while the writer starts (~4 s of simulation, ~20 MB)
    WEAR = 0.05  # growth of the writer's memory after which ``worn`` says to replace it

    def __init__(self, queue_size: int, batch: int = 64):
        ctx = mp.get_context("spawn")
        receiver, self.conn = ctx.Pipe(duplex=False)
        self.replies, sender = ctx.Pipe(duplex=False)
        images, self._images = ctx.Pipe(duplex=False)  # render process -> writer
        # the child holds the only read end of the samples (its EOF means we are gone) and the only
        # write end of the replies (their EOF means it is gone)
        self.proc = start_child(_writer_main, (receiver, sender, images, queue_size), "workbench-writer",
                                (receiver, sender, images))
        self.renderer: RenderProcess | None = None  # started by the first open_render
        self.render_failure: RecordingError | None = None
        self.queue_size, self.batch_size, self.batch = queue_size, batch, []
        # until the child has started (~1 s of imports) messages wait here, so the simulation
        # does not stall on a full pipe
        self.ready, self.backlog = False, []
        self.files: list[str] = []  # the files of the last open
        self.failure: RecordingError | None = None
        self.rss_first = self.rss = 0  # the writer's resident memory after its first and last close

    def open(self, sink_specs: list[dict]) -> None:
        self.files = [str(spec["path"]) for spec in sink_specs]
        self._send(("open", sink_specs))

    def _send(self, msg) -> None:
        if self.failure is not None:
            raise self.failure
        if not self.ready:
            self.backlog.append(msg)
            self._check()
            if not self.ready and len(self.backlog) < self.MAX_BACKLOG:
                if not self.proc.is_alive():
                    self._fail(self._died())
                return
            self.wait_ready()
            msg = None
        try:
            for pending in self.backlog + ([msg] if msg is not None else []):
                self.conn.send(pending)
            self.backlog = []
        except (BrokenPipeError, ConnectionResetError, OSError):
            self._check()
            self._fail(self._died())

    def _fail(self, error: "RecordingError"):
        self.failure = error
        raise error

    def _where(self) -> str:
        if not self.files:
            return "before any file was opened"
        names = ", ".join(Path(f).name for f in self.files)
        return f"in {Path(self.files[0]).parent} ({names})"

    def _recover_hint(self) -> str:
        mcaps = [f for f in self.files if f.endswith(".mcap")]
        return (f"; `workbench recover {mcaps[0]}` rebuilds it with every complete chunk" if mcaps else "")

    def _died(self) -> "RecordingError":
        return RecordingError(f"the recording writer process (pid {self.proc.pid}) died ({ended_how(self.proc)}) "
                              f"{self._where()}{self._recover_hint()}")

    def open_render(self, physics, cell, seed: int) -> None:
        """The render process builds its mirror of the cell of the next recording:
        ``Cell(physics, cell, seed)``, as the simulation built its own."""
        if self.renderer is None:
            self.renderer = RenderProcess(self._images)
        self._render_send(self.renderer.send, ("open", portable(physics), portable(cell), seed))

    def render(self, step: int, state, cameras: list[str]) -> None:
        """Render ``cameras`` in the render process with the cell in ``state`` (its
        ``PoseState.read()``); put ``render.placeholder(camera)`` where each image belongs."""
        self._render_send(self.renderer.request, ("render", step, state, cameras))

    def _render_send(self, send, msg) -> None:
        """``send(msg)`` (False: the render process is gone); a gone render process raises."""
        if self.render_failure is None:
            sent = send(msg)
            how = self.renderer.died() or (None if sent else "the render process is gone")
            if how is not None:
                self.render_failure = RecordingError(f"{how} {self._where()}: the images from then on are "
                                                     "missing, the files hold every other sample")
        if self.render_failure is not None:
            raise self.render_failure

    def _wait(self, kind: str) -> None:
        """Handle the writer's replies until one of ``kind``; a dead writer raises."""
        while True:
            if self.failure is not None:
                raise self.failure
            ready = mp_connection.wait([self.replies, self.proc.sentinel])
            if self.replies in ready:
                if self._receive() == kind:
                    return
            elif not self.replies.poll():  # the sentinel alone: it died, and said nothing more
                self._fail(self._died())

    def wait_ready(self) -> None:
        if not self.ready:
            self._wait("ready")

    def put(self, topic: str, t_ns: int, step: int, payload) -> None:
        if self.failure is not None:
            return  # the demonstration is ending on its error: close_files raises it again
        self.batch.append((topic, t_ns, step, payload))
        if len(self.batch) >= self.batch_size:
            self.flush()

    def flush(self) -> None:
        if self.batch:
            self._send(("data", self.batch))
            self.batch = []
        self._check()

    def _check(self) -> None:
        while self.failure is None and self.replies.poll():
            self._receive()

    def _receive(self) -> str:
        try:
            kind, detail = self.replies.recv()
        except (EOFError, OSError):
            self._fail(self._died())
        if kind == "error":
            raise RuntimeError(f"the recording writer failed:\n{detail}")
        if kind == "oserror":
            self._fail(self._write_failed(detail))
        if kind == "ready":
            self.ready = True
        if kind == "closed" and detail:
            self.rss = detail
            self.rss_first = self.rss_first or detail
        return kind

    def worn(self) -> bool:
        """Whether the writer process has grown by more than WEAR since its first file was closed:
        Rerun 0.41 keeps part of every recording stream it made (a blueprint holds it), ~1 MB per
        demonstration (bench/soak.py), so a long run replaces its writer between takes."""
        return bool(self.rss_first) and self.rss > self.rss_first * (1 + self.WEAR)

    def _write_failed(self, detail: dict) -> "RecordingError":
        full = detail["errno"] in (errno.ENOSPC, errno.EDQUOT)
        what = "the disk is full" if full else "a file could not be written"
        name = Path(detail["filename"]).name if detail["filename"] else "a file"
        return RecordingError(f"{what} {self._where()}: {detail['strerror']} writing {name}; the recording "
                              f"stopped, the demonstrations finished before are complete{self._recover_hint()}"
                              + (" once there is space" if full else ""))

    def close_files(self) -> None:
        """Write what is buffered and finalize the files; returns once they are complete."""
        if self.failure is not None:
            raise self.failure
        self.flush()
        self.wait_ready()  # a demo shorter than the writer's start-up: its backlog goes with the close
        self._send(("close",))
        self._wait("closed")
        if self.render_failure is not None:
            raise self.render_failure
        if self.renderer is not None:
            self.renderer.send(("close",))  # its mirror, until the next open_render

    def shutdown(self) -> None:
        if self.renderer is not None:
            self.renderer.shutdown()
        else:
            self._images.close()
        if self.proc.is_alive():
            try:
                self.conn.send(("exit",))  # after what it was sent (a dead pipe: it is gone already)
            except OSError:
                pass
            self.proc.join(timeout=30)
        self.conn.close()
        self.replies.close()

    def renewed(self) -> "Writer":
        """This writer, or a new one in its place (this one shut down) once it is ``worn`` or
        failed; between takes. The new one starts beside the next take's simulation."""
        if not self.worn() and self.failure is None and self.render_failure is None and self.proc.is_alive():
            return self
        self.shutdown()
        return Writer(self.queue_size, self.batch_size)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.shutdown()
