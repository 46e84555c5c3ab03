"""Work for the worker processes of tests/record/test_parallel.py, in a module that imports little
(a worker imports the module of the function it runs; the test module would bring Hydra and the
whole recorder with it)."""

from __future__ import annotations

import time
from pathlib import Path

from tests.waiting import wait_until
from workbench.errors import ConfigError


def square(unit: tuple[int, Path, int | None], stop) -> int:
    """item² of a unit (item, marks, after): it leaves the mark ``marks/<item>`` as it ends, once
    the mark of item ``after`` is there (so units end out of order); item 3 is a ConfigError."""
    item, marks, after = unit
    if item == 3:
        raise ConfigError("demo.item", "three is refused")
    if after is not None:
        wait_until(lambda: (marks / str(after)).exists() or stop.signal is not None, 120, f"item {after}'s end")
    stop.check()
    (marks / str(item)).touch()
    return item * item


MCAP_MAGIC = b"\x89MCAP0\r\n"  # an MCAP file starts and, once finalized, ends with it


def finalized(mcap: Path) -> bool:
    """``mcap`` has its footer: its writer closed it."""
    if not mcap.exists() or mcap.stat().st_size < 2 * len(MCAP_MAGIC):
        return False
    with open(mcap, "rb") as f:
        f.seek(-len(MCAP_MAGIC), 2)
        return f.read() == MCAP_MAGIC


class Ticks:
    """A teacher that steps the cell ``steps`` times, then returns, or raises (a bug); with
    ``wait_for`` (an MCAP file), it first steps until that file is finalized."""

    def __init__(self, steps: int, fail: bool, wait_for: Path | None):
        self.steps, self.fail, self.wait_for = steps, fail, wait_for

    def run(self, tick, phase, emit) -> dict:
        phase("ticks")
        while self.wait_for is not None and not finalized(self.wait_for):
            for _ in range(50):
                tick()
        for _ in range(self.steps):
            tick()
        if self.fail:
            raise ValueError("a bug in the teacher")
        return {}


def ticks(cell, rng, stem, steps: int, fail: bool = False, wait_for: Path | None = None) -> Ticks:
    """A ``Ticks`` teacher factory (cell, rng, stem), its settings given by functools.partial."""
    return Ticks(steps, fail, wait_for)


class TwoPartError(Exception):
    """An exception whose ``__init__`` takes other arguments than its ``args``: it cannot be
    rebuilt from its reduction, so it cannot come back from a worker as it is."""

    def __init__(self, part: str, why: str):
        super().__init__(f"{part}: {why}")


def fails_oddly(item: int, stop) -> int:
    raise TwoPartError("gripper", "jammed")


def span(unit: tuple[int, Path, int], stop) -> tuple[float, float]:
    """When this unit (item, marks, together) ran (wall clock, s): it leaves ``marks/<item>`` as it
    starts and ends once ``together`` units have started, so that many surely run at once."""
    item, marks, together = unit
    start = time.time()
    (marks / str(item)).touch()
    wait_until(lambda: len(list(marks.iterdir())) >= together, 120, f"{together} units running at once")
    return start, time.time()
