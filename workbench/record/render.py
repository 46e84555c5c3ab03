"""The render process: the images of the cameras with a rate, off the simulation's critical path.

PyBullet's ``getCameraImage`` holds the GIL, so a thread would not run beside the simulation; this
process holds a mirror of the cell (the same ``Cell(physics, cell, seed)``, in its own DIRECT
client), and for each frame due the simulation sends it the cell's ``PoseState`` (every body's base
pose and joint positions, the lights' intensities). It renders each camera due, encodes the image
as the writer would and hands it to the writer process over a pipe of its own, in the order asked;
the writer puts it where the simulation left its place (``RENDERED``) in the stream of samples, so
a recording is the same, message for message, as one rendered in the simulation's process
(``record.render=inline``). Each camera's noise stream is the mirror's copy of it, drawn in the
same order. The process ignores SIGINT/SIGTERM (the simulation decides when a recording ends);
it exits when asked or when the simulation's end of its pipe closes.
"""

from __future__ import annotations

import multiprocessing as mp
import multiprocessing.connection as mp_connection
import queue
import signal
import threading
import traceback
from dataclasses import fields

from workbench.record.children import drain, ended_how, start_child

RENDERED = "rendered"  # the key of a payload whose image the render process sends the writer


def portable(node) -> dict:
    """A config node (DictConfig or dataclass) as plain values, to send to the render process: an
    experiment's schema classes are made at run time (``workbench.config.schema``), not picklable."""
    from omegaconf import OmegaConf

    return OmegaConf.to_container(OmegaConf.create(node), resolve=True)


def generic(values: dict, schema: type):
    """``values`` on the generic ``schema`` (``CellConfig``, ``PhysicsConfig``): the keys it has,
    all a cell reads (an experiment's own nodes are not the cell's)."""
    from omegaconf import OmegaConf

    names = {f.name for f in fields(schema)}
    return OmegaConf.merge(OmegaConf.structured(schema), {k: v for k, v in values.items() if k in names})


def placeholder(camera: str) -> dict:
    """The payload the simulation puts in the stream of samples in place of ``camera``'s image."""
    return {RENDERED: camera}


def _render_main(requests, images, acks) -> None:
    """Builds a mirror per recording (``open``), renders the cameras of each ``render`` request
    into ``images`` as (camera, step, payload), then tells the simulation (``acks``); a failure
    goes to the writer as ("error", traceback), after which the process exits."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    from workbench.cell import Cell  # here: the spawned child imports the simulator only now
    from workbench.cell.mirror import PoseState
    from workbench.config import CellConfig, PhysicsConfig
    from workbench.record.writer import encode_image

    inbox: queue.Queue = queue.Queue()  # emptied at once: the simulation's sends never wait on a render
    threading.Thread(target=drain, args=(requests, inbox, [("close",), ("exit",)]), daemon=True).start()
    mirror = state = None
    try:
        while True:
            msg = inbox.get()
            if msg[0] == "open":
                if mirror is not None:
                    mirror.close()
                _, physics, cell, seed = msg
                mirror = Cell(generic(physics, PhysicsConfig), generic(cell, CellConfig), seed)
                state = PoseState(mirror)
            elif msg[0] == "render":
                _, step, pose, cameras = msg
                state.apply(pose)
                for name in cameras:
                    cam = mirror.cameras[name]
                    data = encode_image(cam.render(mirror.lights), cam.cfg.encoding, cam.cfg.jpeg_quality)
                    images.send((name, step, {"frame_id": f"camera/{name}", "format": cam.cfg.encoding,
                                              "data": data}))
                acks.send(step)
            elif msg[0] == "close" and mirror is not None:
                mirror.close()
                mirror = None
            elif msg[0] == "exit":
                return
    except BaseException:  # noqa: BLE001 - the writer raises it in the simulation
        try:
            images.send(("error", traceback.format_exc()))
        except OSError:
            pass
    finally:
        if mirror is not None:
            mirror.close()


class RenderedImages:
    """The writer's side: the render process's images, read as they come (a thread), taken in order."""

    def __init__(self, conn):
        self.inbox: queue.Queue = queue.Queue()
        self.gone = False
        # EOF: the render process is gone (or never started)
        threading.Thread(target=drain, args=(conn, self.inbox, [None]), daemon=True).start()

    def take(self, camera: str, step: int) -> dict | None:
        """The encoded image of ``camera`` at ``step``; None once the render process is gone (the
        simulation raises its error; the files keep every other sample)."""
        if self.gone:
            return None
        msg = self.inbox.get()
        if msg is None:
            self.gone = True
            return None
        if msg[0] == "error":
            raise RuntimeError(f"the render process failed:\n{msg[1]}")
        if msg[:2] != (camera, step):
            raise RuntimeError(f"the render process sent {msg[0]} at step {msg[1]}, expected {camera} at step {step}")
        return msg[2]


class RenderProcess:
    """The simulation's side: starts the render process, whose images go to ``images`` (the
    send end of the writer process's image pipe, closed here once the child holds it).

    The simulation runs at most ``LEAD`` frames ahead of it (``request`` waits for its
    acknowledgements, or its death): the files follow the simulation closely, as inline (a Ctrl-C
    lands in the demonstration it interrupts, not in a backlog of frames), and the loop's time
    includes what rendering holds it back by."""

    LEAD = 4

    def __init__(self, images):
        ctx = mp.get_context("spawn")
        receiver, self.conn = ctx.Pipe(duplex=False)
        self.acks, acks = ctx.Pipe(duplex=False)
        # the child holds the only read end of the requests (its EOF means we are gone) and the only
        # write ends of the images and the acknowledgements (their EOF means it is gone)
        self.proc = start_child(_render_main, (receiver, images, acks), "workbench-render", (receiver, images, acks))
        self.pending = 0  # render requests not acknowledged yet

    def request(self, msg) -> bool:
        """Send a render request once fewer than LEAD are pending; False if the process is gone."""
        while self.acks.poll() or self.pending >= self.LEAD:
            if self.acks not in mp_connection.wait([self.acks, self.proc.sentinel]):
                return False
            try:
                self.acks.recv()
            except (EOFError, OSError):
                return False
            self.pending -= 1
        self.pending += 1
        return self.send(msg)

    def send(self, msg) -> bool:
        """False if the process is gone."""
        try:
            self.conn.send(msg)
            return True
        except (BrokenPipeError, ConnectionResetError, OSError):
            return False

    def died(self) -> str | None:
        """How the process ended (None while it runs)."""
        if self.proc.is_alive():
            return None
        return f"the render process (pid {self.proc.pid}) died ({ended_how(self.proc)})"

    def shutdown(self) -> None:
        if self.proc.is_alive():
            self.send(("exit",))
            self.proc.join(timeout=30)
        self.conn.close()
        self.acks.close()
