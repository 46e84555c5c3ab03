"""The record's child processes (the writer, the render process): how they start, how their
pipes are emptied, how a dead one is named."""

from __future__ import annotations

import multiprocessing as mp
import queue
import signal
from contextlib import contextmanager


def drain(conn, inbox: queue.Queue, at_end: list) -> None:
    """A reader thread's loop: empties the pipe ``conn`` into ``inbox`` at once, so the sender's
    sends return as soon as the bytes are copied; at EOF (the sender is gone) puts ``at_end``'s
    messages. Ends after an ("exit",) message."""
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            for end in at_end:
                inbox.put(end)
            return
        inbox.put(msg)
        if msg[0] == "exit":
            return


def start_child(target, args: tuple, name: str, handed: tuple):
    """A spawned daemon process running ``target(*args)``; ``handed``, the connections it holds
    the ends of, are closed here once it has them."""
    proc = mp.get_context("spawn").Process(target=target, args=args, daemon=True, name=name)
    with _spawn_start_method():
        proc.start()
    for conn in handed:
        conn.close()
    return proc


def ended_how(proc) -> str:
    """How a child process ended: killed by a signal, an exit code, or its pipe closed."""
    proc.join(timeout=1.0)
    code = proc.exitcode
    return (f"killed by {signal.Signals(-code).name}" if code is not None and code < 0 else
            f"exit code {code}" if code is not None else "its pipe closed")


@contextmanager
def _spawn_start_method():
    """A spawned child inherits the parent's *global* start method; inside a joblib (loky) worker
    that is 'loky', which the child cannot resolve. Present 'spawn' while starting a child."""
    current = mp.get_start_method(allow_none=True)
    if current in (None, "fork", "spawn", "forkserver"):
        yield
        return
    mp.set_start_method("spawn", force=True)
    try:
        yield
    finally:
        mp.set_start_method(current, force=True)
