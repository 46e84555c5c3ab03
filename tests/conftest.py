"""Shared fixtures: composed configs, one real recorded run (2 demos) per test session, and the slow
real runs of the end-to-end tests, made in the background (``background_run``).

Under pytest-xdist (``make test`` runs ``-n auto --dist loadfile``) every file's tests run in one
worker, so a module's runs are made once; a session's runs (``recorded_run``) are made once for all
workers (``made_once``); the files with slow runs are handed out first, so the other worker fills
the time with the unit tests."""

from __future__ import annotations

import fcntl
import json
import os
import subprocess
import threading
from pathlib import Path

# One OpenBLAS thread, in the tests and the `workbench` commands they start (set before numpy loads):
# the learners' matrices are tiny, and on 2 busy cores OpenBLAS's threads only wait for each other
# (fitting seed 000's skills: 1.2 s with one thread, 32 s with two while another process runs).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402
from hydra import compose, initialize_config_dir  # noqa: E402

from workbench.apps import CONF_DIR  # noqa: E402
from workbench.experiment import register_configs  # noqa: E402

register_configs()
ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"


def make_config(*overrides: str, name: str = "config"):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(name, overrides=list(overrides))


def markdown_tables(md: str) -> list[list[list[str]]]:
    """Every Markdown table of a page as rows of cells (header first, separator left out)."""
    tables, current = [], []
    for line in md.splitlines() + [""]:
        if line.startswith("|"):
            if not line.startswith("|---"):
                current.append([c.strip() for c in line.strip("|").split(" | ")])
        elif current:
            tables.append(current)
            current = []
    return tables


@pytest.fixture(scope="session")
def config():
    return make_config


XDIST_WORKER = os.environ.get("PYTEST_XDIST_WORKER")  # gw0, gw1, ... in a pytest-xdist worker


def made_once(tmp_path_factory, name: str, make) -> Path:
    """A directory ``name`` that ``make(directory)`` fills once per test session, also across
    pytest-xdist workers (they share the parent of their base temp directories): the first worker
    to lock it makes it, the others wait for it and use it."""
    if XDIST_WORKER is None:
        out = tmp_path_factory.mktemp(name)
        make(out)
        return out
    root = tmp_path_factory.getbasetemp().parent
    out, done = root / name, root / f"{name}.done"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            out.mkdir(exist_ok=True)
            make(out)
            done.touch()
    return out


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory) -> Path:
    """A real run of the default experiment: 2 scripted demonstrations, seed 0, recorded at once
    (``jobs=2``: two worker processes; tests/record/test_parallel.py compares it with a serial run)."""
    from workbench.experiment import record as record_run

    out = made_once(tmp_path_factory, "run", lambda out: record_run(make_config("demos=2", "seed=0", "jobs=2"), out))
    assert json.loads((out / "run.json").read_text())["demos"]
    return out


_CHILDREN: set[subprocess.Popen] = set()  # workbench commands running now


def workbench(*args: str, cwd: Path, timeout: float = 900) -> str:
    """``workbench ARGS`` run in ``cwd``; asserts it exits 0 (showing the end of its output); its stdout."""
    with subprocess.Popen([str(VENV_BIN / "workbench"), *args], cwd=cwd, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True) as proc:
        _CHILDREN.add(proc)
        try:
            out, err = proc.communicate(timeout=timeout)
        except BaseException:
            proc.kill()
            raise
        finally:
            _CHILDREN.discard(proc)
    assert proc.returncode == 0, f"workbench {' '.join(args)} exited {proc.returncode}\n{out[-2000:]}\n{err[-3000:]}"
    return out


@pytest.fixture(scope="session")
def cli_recorded_run(tmp_path_factory) -> tuple[Path, str]:
    """The default experiment's first demonstration, seed 0, recorded by `workbench record demos=1`:
    the run directory and what the command printed."""
    def make(out: Path) -> None:
        (out / "stdout.txt").write_text(workbench("record", "demos=1", f"hydra.run.dir={out}", cwd=out))

    out = made_once(tmp_path_factory, "cli_run", make)
    return out, (out / "stdout.txt").read_text()


def record_learn_evaluate(work: Path, *overrides: str, evaluate: tuple[str, ...] = ()) -> Path:
    """A seed 001 run made as a user makes it: `workbench record OVERRIDES` into ``work``, then
    `workbench learn` and `workbench evaluate EVALUATE` on it (the run's recorded settings apply)."""
    workbench("record", *overrides, f"hydra.run.dir={work}", cwd=work)
    workbench("learn", f"run={work}", cwd=work)
    workbench("evaluate", f"run={work}", *evaluate, cwd=work)
    return work


class BackgroundRun:
    """A slow real run that tests of one module share, made by ``make(work_dir)`` with `workbench`
    commands (subprocesses: they run on another core than the tests). When the session starts, a
    worker thread starts making the runs its tests need, the one needed last first; a test that needs
    a run nobody has started makes it itself, else it waits for it. Tests that need a run go after
    the others (``pytest_collection_modifyitems``), so the runs are made while those others run.
    In a pytest-xdist worker, which files it will get is not known ahead: each run is made when a
    test first needs it (the other worker runs tests meanwhile)."""

    runs: list[BackgroundRun] = []

    def __init__(self, make):
        self.make, self.name, self.module = make, make.__name__, make.__module__
        self.work: Path | None = None
        self._claim, self._done = threading.Lock(), threading.Event()
        self._value, self._error = None, None

    def needed_by(self, item) -> bool:
        module = getattr(item, "module", None)
        return module is not None and module.__name__ == self.module and self.name in item.fixturenames

    def claim(self) -> bool:
        """True once: for whoever makes the run (or cancels it)."""
        return self._claim.acquire(blocking=False)

    def make_now(self) -> None:
        try:
            self._value = self.make(self.work)
        except BaseException as exc:  # raised again in every test that needs the run
            self._error = exc
        finally:
            self._done.set()

    def get(self, tmp_path_factory):
        if self.work is None:  # not started by background_runs (a pytest-xdist worker): made here, now
            self.work = tmp_path_factory.mktemp(self.name)
        if self.claim():
            self.make_now()
        self._done.wait()
        if self._error is not None:
            raise self._error
        return self._value


def background_run(make):
    """``@background_run def name(work: Path): ...``: a module fixture ``name``, the value ``make``
    returns for a fresh directory, made in the background (see ``BackgroundRun``)."""
    run = BackgroundRun(make)
    BackgroundRun.runs.append(run)
    return pytest.fixture(scope="module", name=run.name)(lambda tmp_path_factory: run.get(tmp_path_factory))


def pytest_collection_modifyitems(items):
    """The tests that need a background run last, each group in its order; under pytest-xdist the
    files of slow tests first (longest work first: the workers end together)."""
    if XDIST_WORKER is None:
        items.sort(key=lambda item: any(run.needed_by(item) for run in BackgroundRun.runs))
        return
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow_files)


@pytest.fixture(scope="session", autouse=True)
def background_runs(request, tmp_path_factory):
    """Start the background runs the session's tests need (in a pytest-xdist worker: none ahead)."""
    if XDIST_WORKER is not None:
        yield
        return
    first_need = {}
    for i, item in enumerate(request.session.items):
        for run in BackgroundRun.runs:
            if run.needed_by(item):
                first_need.setdefault(run, i)
    runs = sorted(first_need, key=first_need.get)
    for run in runs:
        run.work = tmp_path_factory.mktemp(run.name)

    def worker():
        for run in reversed(runs):
            if run.claim():
                run.make_now()

    thread = threading.Thread(target=worker, name="background runs", daemon=True)
    thread.start()
    yield
    for run in runs:  # the session is over: none is started any more, the one being made is stopped
        run.claim()
    for proc in list(_CHILDREN):
        proc.terminate()
    thread.join()
