"""Independent units of work (demonstrations, closed-loop seeds, executions) in parallel processes,
and Ctrl-C / SIGTERM handling between physics steps, for one process or many.

``run_parallel`` runs ``work(item, stop)`` for every item in ``jobs`` worker processes (joblib's
loky executor) and returns the results in the items' order. The parent alone decides when work
stops, as for the recorder's writer process: workers ignore SIGINT and SIGTERM (a Ctrl-C reaches
the whole process group) and obey the parent, which forwards the first signal as ``STOP`` (each
unit stops between physics steps and finalizes its files) and a second as ``AT_ONCE``. Once a
signal came or a unit failed, no further unit starts; the running ones end, then the first failure
is raised (naming its unit) or ``KeyboardInterrupt``.
"""

from __future__ import annotations

import os
import signal
import threading
import time
import traceback
from collections import deque
from concurrent.futures import FIRST_COMPLETED, wait
from contextlib import contextmanager
from typing import Any, Callable, Sequence

from tqdm import tqdm

from workbench.errors import ConfigError
from workbench.jobserver import ENV as JOBSERVER_ENV
from workbench.jobserver import Slots

STOP, AT_ONCE = signal.SIGUSR1, signal.SIGUSR2  # parent -> worker: stop between steps / at once


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def resolve_jobs(jobs: int, units: int | None = None, key: str = "jobs") -> int:
    """``jobs`` as a number of processes: 0 = the cores available; at most ``units``."""
    if jobs < 0:
        raise ConfigError(key, f"got {jobs}, expected >= 0 (0 = the cores available, 1 = one at a time)")
    n = jobs or cores()
    return max(1, min(n, units)) if units is not None else n


class StopRequest:
    """Ctrl-C / SIGTERM while recording. The first signal is only noted, and acted on between
    physics steps, so a step, its samples and their writes to the writer are never cut in half
    (blocking the signal would not do: another thread may take it); a second one stops at once."""

    def __init__(self):
        self.signal: int | None = None

    def check(self) -> None:
        if self.signal is not None:
            raise KeyboardInterrupt(f"signal {self.signal}")


@contextmanager
def stop_between_steps(on_signal: Callable[[int, int], None] | None = None):
    """A ``StopRequest`` that SIGINT and SIGTERM set while the block runs (in the main thread).
    ``on_signal(signum, count)``: called for each signal instead of raising at the second."""
    stop = StopRequest()
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return
    count = 0

    def handler(signum, frame):
        nonlocal count
        count += 1
        if stop.signal is None:
            stop.signal = signum
        if on_signal is not None:
            on_signal(signum, count)
        elif count > 1:
            raise KeyboardInterrupt(f"signal {signum} (second)")

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


class UnitFailed(RuntimeError):
    """A unit of ``run_parallel`` failed in its worker process (the worker died, or its exception
    could not come back as it was)."""


# -- in a worker process -------------------------------------------------------------------------
_worker_stop = StopRequest()  # the parent's stop request, in a worker
_unit_running = False


def _worker_init() -> None:
    def stop(signum, frame):
        if _worker_stop.signal is None:
            _worker_stop.signal = signum

    def at_once(signum, frame):
        stop(signum, frame)
        if _unit_running:  # idle in the executor's queue, it would break the pool
            raise KeyboardInterrupt("stopped at once")

    os.environ.pop(JOBSERVER_ENV, None)  # the parent's cores, not the worker's (its descriptors are not inherited)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.signal(STOP, stop)
    signal.signal(AT_ONCE, at_once)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {STOP, AT_ONCE})  # blocked by the parent until now
    threading.Thread(target=_exit_with_parent, args=(os.getppid(),), daemon=True).start()


def _exit_with_parent(parent: int) -> None:
    """A worker whose parent died (SIGKILL) ends its unit between steps, as on a stop, and exits:
    no one is left to collect the result or send the next unit."""
    while os.getppid() == parent:
        time.sleep(1.0)
    if _worker_stop.signal is None:
        _worker_stop.signal = STOP
    while _unit_running:
        time.sleep(0.1)
    os._exit(1)


def _portable(exc: BaseException) -> BaseException:
    """``exc`` if it can be rebuilt from its own reduction in the parent (what the executor's
    transport does with it), else a UnitFailed with its text: an exception whose ``__init__``
    takes other arguments than its ``args`` would otherwise fail there, without its message."""
    try:
        rebuild, args = exc.__reduce_ex__(2)[:2]
        rebuild(*args)
        return exc
    except Exception:  # noqa: BLE001 - any exception that cannot be rebuilt
        return UnitFailed(f"{type(exc).__name__}: {exc}")


def _run_unit(work, item) -> tuple[str, Any, str]:
    """(status, value, traceback) of ``work(item, stop)`` in a worker: ok | interrupted | error | skipped."""
    global _unit_running
    if _worker_stop.signal is not None:
        return "skipped", None, ""
    _unit_running = True
    try:
        return "ok", work(item, _worker_stop), ""
    except KeyboardInterrupt:
        return "interrupted", None, ""
    except BaseException as exc:  # noqa: BLE001 - the parent raises it, naming the unit
        return "error", _portable(exc), traceback.format_exc()
    finally:
        _unit_running = False


# -- in the parent -------------------------------------------------------------------------------
@contextmanager
def _blocked(signals):
    """Block ``signals`` in this thread (and the threads and processes it starts meanwhile)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def run_parallel(work: Callable[[Any, StopRequest], Any], items: Sequence, jobs: int, desc: str,
                 unit: str = "run", label: Callable[[int], str] | None = None,
                 done: Callable[[int, Any], None] | None = None) -> list:
    """``work(item, stop)`` of every item in ``jobs`` processes; the results in the items' order.

    ``work`` must be picklable (a module-level function) and must act on ``stop.check()``;
    ``done(i, result)`` is called here as each unit ends (e.g. to write a summary); ``label(i)``
    names unit i in errors (default ``"<unit> i"``). A progress bar counts the units that ended."""
    from joblib.externals.loky import ProcessPoolExecutor  # deferred: only parallel runs start workers
    from joblib.externals.loky.process_executor import BrokenProcessPool

    label = label or (lambda i: f"{unit} {i}")
    slots = Slots.from_env()  # started by `workbench reproduce`: units beyond the first need a free core
    results: list = [None] * len(items)
    failures: list[tuple[int, BaseException, str]] = []
    interrupted = False
    pool = None

    def forward(signum: int, count: int) -> None:
        if count > 2:  # a third signal: abandon the workers (their writers finalize the files)
            raise KeyboardInterrupt(f"signal {signum} (third)")
        for pid in list(getattr(pool, "_processes", {})):  # loky's workers by pid
            try:
                os.kill(pid, STOP if count == 1 else AT_ONCE)
            except ProcessLookupError:
                pass

    with stop_between_steps(forward) as stop, _blocked({STOP, AT_ONCE}):
        pool = ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init)
        progress = tqdm(total=len(items), desc=desc, unit=unit)
        pending, running = deque(enumerate(items)), {}
        try:
            while True:
                while pending and len(running) < jobs and stop.signal is None and not failures:
                    if slots is not None and len(running) > slots.held and not slots.take():
                        break  # no core free: the units running go on, the next waits
                    i, item = pending.popleft()
                    running[pool.submit(_run_unit, work, item)] = i
                if not running:
                    break
                now = "running " + ", ".join(str(i) for i in sorted(running.values()))
                if progress.postfix != now:
                    progress.set_postfix_str(now)
                finished, _ = wait(running, timeout=1.0, return_when=FIRST_COMPLETED)
                for future in finished:
                    i = running.pop(future)
                    if slots is not None and slots.held > max(0, len(running) - 1):
                        slots.give()  # its core back to the study
                    try:
                        status, value, tb = future.result()
                    except BrokenProcessPool as exc:  # the worker died (killed, out of memory)
                        status, value, tb = "error", UnitFailed(f"{label(i)}: its worker process died: {exc}"), ""
                    except BaseException as exc:  # noqa: BLE001 - its result could not come back
                        status, value, tb = "error", UnitFailed(
                            f"{label(i)}: its result could not be sent back from its worker process: {exc}"), ""
                    if status == "ok":
                        results[i] = value
                        if done is not None:
                            done(i, value)
                    elif status == "error":
                        failures.append((i, value, tb))
                    elif status == "interrupted":
                        interrupted = True
                    if status in ("ok", "error"):
                        progress.update()
            pool.shutdown(wait=True)
        except BaseException:
            pool.shutdown(wait=True, kill_workers=True)
            raise
        finally:
            progress.close()
            if slots is not None:
                slots.give_all()
    if failures:
        failures.sort(key=lambda f: f[0])
        i, exc, tb = failures[0]
        others = [label(j) for j, _, _ in failures[1:]]
        exc.add_note(f"in {label(i)}, run by a worker process of {desc!r}"
                     + (f" (also failed: {', '.join(others)})" if others else ""))
        if tb:
            exc.add_note(f"its traceback in the worker:\n{tb}")
        raise exc
    if interrupted or stop.signal is not None:
        raise KeyboardInterrupt(f"signal {stop.signal}")
    return results
