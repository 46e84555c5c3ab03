"""The jobserver of `workbench reproduce` (workbench.jobserver): a stage runs one unit on its own
core and one more at once per free core it takes from the pipe, and gives every one back."""

from __future__ import annotations

import os

import pytest

from tests.record.parallel_work import span
from workbench.jobserver import ENV, JobServer, Slots
from workbench.parallel import run_parallel


def _most_at_once(spans) -> int:
    edges = sorted([(s, 1) for s, _ in spans] + [(e, -1) for _, e in spans], key=lambda x: (x[0], x[1]))
    now = most = 0
    for _, d in edges:
        now += d
        most = max(most, now)
    return most


def _free(server: JobServer) -> int:
    """The bytes in the pipe (read out, then put back)."""
    n = 0
    while True:
        try:
            n += len(os.read(server.read_fd, 64))
        except BlockingIOError:
            server.give(n)
            return n


@pytest.mark.parametrize("free, most", [(0, 1), (1, 2), (3, 3)])
def test_units_beyond_the_first_run_only_on_the_free_cores(monkeypatch, tmp_path, free, most):
    with JobServer(free=free) as server:
        monkeypatch.setenv(ENV, f"{server.read_fd},{server.write_fd}")
        spans = run_parallel(span, [(i, tmp_path, most) for i in range(3)], 3, "spans")
        assert _most_at_once(spans) == most
        assert _free(server) == free  # every core given back


def test_no_pipe_means_no_limit_and_a_stale_name_is_ignored(monkeypatch, tmp_path):
    monkeypatch.delenv(ENV, raising=False)
    assert Slots.from_env() is None
    assert _most_at_once(run_parallel(span, [(i, tmp_path, 2) for i in range(2)], 2, "spans")) == 2
    monkeypatch.setenv(ENV, "998,999")  # descriptors this process does not have
    assert Slots.from_env() is None
