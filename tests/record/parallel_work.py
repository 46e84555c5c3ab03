"""Work for the worker processes of tests/record/test_parallel.py, in a module that imports little
(a worker imports the module of the function it runs; the test module would bring Hydra and the
whole recorder with it)."""

from __future__ import annotations

import time
from pathlib import Path

from workbench.errors import ConfigError


def slow_square(item: int, stop) -> int:
    """item², the smaller items later (so units end out of order); item 3 is a ConfigError."""
    if item == 3:
        raise ConfigError("demo.item", "three is refused")
    time.sleep(0.3 * (4 - item))
    stop.check()
    return item * item


class Ticks:
    """A teacher that steps the cell ``steps`` times, then returns, or leaves the file ``signal``
    and raises (a bug); with ``wait_for``, it steps on until that file exists, then ``steps`` more."""

    def __init__(self, steps: int, fail: bool, signal: Path | None, wait_for: Path | None):
        self.steps, self.fail, self.signal, self.wait_for = steps, fail, signal, wait_for

    def run(self, tick, phase, emit) -> dict:
        phase("ticks")
        while self.wait_for is not None and not self.wait_for.exists():
            tick()
        for _ in range(self.steps):
            tick()
        if self.fail:
            self.signal.touch()
            raise ValueError("a bug in the teacher")
        return {}


def ticks(cell, rng, stem, steps: int, fail: bool = False, signal: Path | None = None,
          wait_for: Path | None = None) -> Ticks:
    """A ``Ticks`` teacher factory (cell, rng, stem), its settings given by functools.partial."""
    return Ticks(steps, fail, signal, wait_for)
