"""Waiting in tests: on a condition (a file appearing, pty output, a process state) with a
timeout, never for a fixed time. ``wait_until`` is the one place a test's wait polls."""

from __future__ import annotations

import time
from typing import Callable, TypeVar

T = TypeVar("T")


def wait_until(condition: Callable[[], T], timeout: float, what: str, poll: float = 0.02,
               failing: Callable[[], str] | None = None) -> T:
    """``condition()``'s first true value, checked every ``poll`` s; an AssertionError naming
    ``what`` after ``timeout`` s (with ``failing()``'s text: what was seen instead). ``failing``
    is also asked on every poll: a text there (a process that exited) fails at once."""
    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        problem = failing() if failing is not None else ""
        assert not problem, f"{what}: {problem}"
        assert time.monotonic() < deadline, f"{what}: not within {timeout:g} s"
        time.sleep(poll)


def exited(proc) -> str:
    """For ``failing``: a text once the ``subprocess.Popen`` ``proc`` has exited, else ''."""
    if proc.poll() is None:
        return ""
    out, err = proc.communicate()
    text = (err or b"")[-2000:]
    return f"the process exited {proc.returncode}: {text.decode(errors='replace') if isinstance(text, bytes) else text}"
