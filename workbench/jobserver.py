"""Cores shared by the processes of one `workbench reproduce`, as GNU make's jobserver shares them: a
pipe holds one byte per core nobody uses. A stage process always runs one unit (its own core) and
takes a byte for each further unit it runs at once, giving it back when that unit ends; a preset
that has ended gives its core to the pipe. So a stage that runs alone at the end of the study gets
every core, and no more units run than there are cores.

The pipe's two descriptors reach the stages, and only them, through ``WORKBENCH_JOBSERVER`` ("R,W")
and ``pass_fds``. A process killed while it holds bytes loses them: the study then runs narrower,
never wider.
"""

from __future__ import annotations

import os

ENV = "WORKBENCH_JOBSERVER"


class JobServer:
    """The pipe, in the process that starts the stages; ``free`` bytes in it to begin with."""

    def __init__(self, free: int = 0):
        self.read_fd, self.write_fd = os.pipe()
        os.set_blocking(self.read_fd, False)
        self.give(free)

    def give(self, n: int = 1) -> None:
        if n > 0:
            os.write(self.write_fd, b"+" * n)

    def env(self) -> dict[str, str]:
        """The environment of a stage: this one with the pipe named."""
        return {**os.environ, ENV: f"{self.read_fd},{self.write_fd}"}

    @property
    def fds(self) -> tuple[int, int]:
        return self.read_fd, self.write_fd

    def close(self) -> None:
        for fd in self.fds:
            os.close(fd)

    def __enter__(self) -> "JobServer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Slots:
    """A stage's side of the pipe: ``take()`` a core for one more unit at once, ``give()`` it back."""

    def __init__(self, read_fd: int, write_fd: int):
        self.read_fd, self.write_fd = read_fd, write_fd
        self.held = 0

    @classmethod
    def from_env(cls) -> "Slots | None":
        """The pipe this process was given, or None (not started by `workbench reproduce`)."""
        value = os.environ.get(ENV, "")
        try:
            read_fd, write_fd = (int(v) for v in value.split(","))
            os.fstat(read_fd), os.fstat(write_fd)
        except (ValueError, OSError):
            return None
        os.set_blocking(read_fd, False)
        return cls(read_fd, write_fd)

    def take(self) -> bool:
        try:
            got = os.read(self.read_fd, 1)
        except BlockingIOError:
            return False
        self.held += len(got)
        return bool(got)

    def give(self) -> None:
        if self.held > 0:
            os.write(self.write_fd, b"+")
            self.held -= 1

    def give_all(self) -> None:
        while self.held:
            self.give()
