"""The run folder: every path a run (or a `--multirun` sweep) holds, named in one place.

``recordings/<name>/<time>/`` as `workbench record` writes it::

    run.json                  the run's summary (experiment, seed, demos), written after every demo
    .hydra/config.yaml        the resolved config; .hydra/overrides.yaml the command line's overrides
    demo_NNN.mcap / .rrd      one recording per demonstration
    scripts/demo_NNN.amp      AMP scripts the demonstrations ran (seed 000)
    models/                   what `workbench learn` fitted (models/skill/: seed 001's skill)
    evaluation.json           what `workbench evaluate` measured
    executions/               recordings of evaluation runs (learned skills executed in the cell)
    closed_loop/              seed 000's closed loop: its bound script and recordings
    discarded/                teleoperated demonstrations the operator discarded
    export/                   what `workbench export` wrote (frames.parquet, outcomes.parquet, images/)

A sweep folder holds Hydra's ``multirun.yaml`` and one such run per job (``0/``, ``1/``, ...).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import yaml

from workbench.errors import RecordingError, RecordingExists

DEMO_FILE = re.compile(r"demo_(\d+)")  # demo_NNN (.mcap / .rrd): ``demo_stem``'s names


def claim_dir(path) -> str:
    """Create a new folder at ``path``, atomically and exclusively (``os.mkdir``): if it exists
    (another run started in the same second), ``path-1``, ``path-2``, ... whichever is free first.
    Its parents are made as needed. The run folders' resolver (``${claim_dir:...}`` in
    conf/config.yaml's ``hydra.run.dir`` and ``hydra.sweep.dir``, cached per config, so every job
    of one sweep shares its folder)."""
    base = Path(str(path))
    base.parent.mkdir(parents=True, exist_ok=True)
    for n in range(10_000):
        candidate = base if n == 0 else base.with_name(f"{base.name}-{n}")
        try:
            os.mkdir(candidate)
        except FileExistsError:
            continue
        return str(candidate)
    raise RecordingError(f"{base}: 10,000 run folders of this name exist; choose another out_dir")


def _exists(path) -> RecordingExists:
    return RecordingExists(f"{path}: exists; a recording is never written over (another run in this "
                          f"folder?); record into a new folder")


def ensure_new(path) -> None:
    """A RecordingError if ``path`` exists (checked before a writer process opens it exclusively)."""
    if os.path.lexists(path):
        raise _exists(path)


def create_exclusive(path) -> None:
    """Create the empty file ``path``, failing with a RecordingError if it exists (``O_EXCL``): no
    recording is ever written over."""
    try:
        os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644))
    except FileExistsError:
        raise _exists(path) from None


@dataclass(frozen=True)
class RunDir:
    path: Path

    def __init__(self, path):
        object.__setattr__(self, "path", Path(path))

    def __fspath__(self) -> str:
        return str(self.path)

    def __truediv__(self, other) -> Path:
        return self.path / other

    # -- the files of a run -------------------------------------------------------------------
    @property
    def summary_file(self) -> Path:
        return self.path / "run.json"

    @property
    def config_file(self) -> Path:
        return self.path / ".hydra" / "config.yaml"

    @property
    def overrides_file(self) -> Path:
        return self.path / ".hydra" / "overrides.yaml"

    @property
    def models(self) -> Path:
        return self.path / "models"

    @property
    def skill(self) -> Path:
        """Seed 001's learned skill (`workbench learn` of a precision run)."""
        return self.models / "skill"

    @property
    def skill_summary(self) -> Path:
        """What `workbench learn` of a precision run says of the skill's actions."""
        return self.skill / "summary.json"

    @property
    def evaluation(self) -> Path:
        return self.path / "evaluation.json"

    @property
    def executions(self) -> Path:
        return self.path / "executions"

    @property
    def closed_loop(self) -> Path:
        return self.path / "closed_loop"

    @property
    def discarded(self) -> Path:
        return self.path / "discarded"

    @staticmethod
    def fresh_recordings(folder: Path) -> Path:
        """``folder`` (an evaluation's executions/ or closed_loop/), made if needed and emptied of a
        previous evaluation's recordings (``*.mcap``, ``*.rrd``): recordings are created, never
        written over, so a new evaluation removes the old one's first."""
        folder.mkdir(parents=True, exist_ok=True)
        for old in [*folder.glob("*.mcap"), *folder.glob("*.rrd")]:
            old.unlink()
        return folder

    def demo_stem(self, demo: int) -> Path:
        """``demo_NNN`` (add .mcap / .rrd)."""
        return self.path / f"demo_{demo:03d}"

    def script(self, stem: str) -> Path:
        """The AMP script recorded beside demonstration ``stem``."""
        return self.path / "scripts" / f"{stem}.amp"

    def demo_files(self) -> list[Path]:
        """The run's demonstration MCAPs in run.json order (sorted demo_*.mcap without a run.json)."""
        run_json = self.summary_file
        if not run_json.exists():
            files = sorted(self.path.glob("demo_*.mcap"))
            if not files:
                raise RecordingError(f"{self.path}: no run.json and no demo_*.mcap; expected a run directory")
            return files
        try:
            demos = json.loads(run_json.read_text())["demos"]
        except (ValueError, KeyError, TypeError) as exc:
            raise RecordingError(f"{run_json}: expected JSON with a 'demos' list ({exc})") from None
        files = []
        for d in demos:
            if not d.get("mcap"):
                raise RecordingError(f"{run_json}: demo {d.get('demo')} has no mcap (recorded with "
                                     f"record.mcap=false?); segments are read from the MCAP files")
            files.append(self.path / Path(d["mcap"]).name)  # the run directory may have moved
        return files

    @staticmethod
    def demo_index(recording) -> int:
        """The demo index of a recording (a ``Recording`` or the path of its .mcap): its /events
        demo_start's, else the NNN of its file name demo_NNN."""
        if isinstance(recording, (str, Path)):
            from workbench.record.reader import Recording  # deferred: cv2, pandas, only to open a file

            with Recording.open(recording) as rec:
                return RunDir.demo_index(rec)
        if "/events" in recording.topics:
            for event in recording.event_list():
                if event.get("event") == "demo_start" and "demo" in event:
                    return int(event["demo"])
        match = DEMO_FILE.fullmatch(recording.path.stem)
        if match is None:
            raise RecordingError(f"{recording.path}: no /events demo_start with a demo index and the file is not "
                                 f"named demo_NNN.mcap; expected one of them to give the demo index")
        return int(match.group(1))

    # -- reading and writing ------------------------------------------------------------------
    def summary(self) -> dict:
        """run.json: {experiment, seed, demos: [{demo, outcome, ..., mcap, rrd}]}."""
        try:
            return json.loads(self.summary_file.read_text())
        except (OSError, ValueError) as exc:
            raise RecordingError(f"{self.summary_file}: unreadable run summary ({exc})") from None

    def claim_summary(self, summary: dict) -> None:
        """Write the first run.json of a run; a RecordingError if the folder has one (another run's)."""
        create_exclusive(self.summary_file)
        self.write_summary(summary)

    def write_summary(self, summary: dict) -> None:
        """Replace run.json atomically (a new file renamed over it: a reader, a kill or a full disk
        mid-write never sees half of it; a write that fails leaves the previous one whole)."""
        with tempfile.NamedTemporaryFile("w", dir=self.path, prefix=".run.json.", suffix=".tmp",
                                         delete=False) as f:  # a new file of a unique name
            try:
                f.write(json.dumps(summary, indent=2))
                f.flush()
            except BaseException:
                f.close()
                os.unlink(f.name)
                raise
        os.replace(f.name, self.summary_file)

    def write_config(self, config_yaml: str) -> None:
        self.config_file.parent.mkdir(parents=True, exist_ok=True)
        self.config_file.write_text(config_yaml)

    def config(self) -> dict | None:
        """The recorded config as plain data: ``.hydra/config.yaml``, else the first demonstration's
        manifest (a run folder copied without Hydra's files); None when neither exists."""
        if self.config_file.is_file():
            source, text = self.config_file, self.config_file.read_text()
        else:
            demos = sorted(self.path.glob("demo_*.mcap"))
            if not demos:
                return None
            from workbench.record.reader import Recording  # deferred: cv2, pandas, for old run folders only

            with Recording.open(demos[0]) as rec:
                source, text = demos[0], rec.manifest.get("config", "")
        try:
            return yaml.safe_load(text) or None
        except yaml.YAMLError as exc:
            raise RecordingError(f"{source}: unreadable config ({exc})") from None

    def overrides(self) -> list[str]:
        """The job's Hydra overrides, empty when Hydra wrote none."""
        if not self.overrides_file.is_file():
            return []
        return list(yaml.safe_load(self.overrides_file.read_text()) or [])

    def has_demos(self) -> bool:
        """A run that recorded at least one demonstration (an aborted start records none)."""
        try:
            return bool(self.summary().get("demos"))
        except RecordingError:
            return False

    def discard_if_unrecorded(self) -> bool:
        """Remove the folder of a run that failed before recording anything (no demo file in it:
        Hydra's .hydra/ and a log at most), so that nothing finds it as a run; whether it did."""
        if not self.path.is_dir() or any(self.path.glob("demo_*")):
            return False
        shutil.rmtree(self.path, ignore_errors=True)
        return True

    # -- sweeps -------------------------------------------------------------------------------

    @property
    def is_sweep(self) -> bool:
        """A `--multirun` sweep: Hydra's multirun.yaml, and jobs with a run.json below it."""
        return (self.path / "multirun.yaml").is_file() and any(self.path.glob("*/run.json"))

    def jobs(self) -> list["RunDir"]:
        """A sweep's job runs in numeric order (0, 1, ..., 10)."""
        jobs = [p.parent for p in self.path.glob("*/run.json")]
        return [RunDir(p) for p in sorted(jobs, key=lambda p: (len(p.name), p.name))]

    @property
    def report_folder(self) -> Path:
        """Where `workbench report` puts its report below ``<reports_dir>/<experiment>/``: the run's
        folder name (``2026-01-02_10-11-12``, ``reproduce_quick_<time>``), ``<sweep>/<job>`` for one
        job of a sweep (where the sweep's report puts it), a sweep's folder name for the sweep; so no
        run's report replaces another's."""
        path = self.path.resolve()  # run=. names its folder too
        if not self.is_sweep and RunDir(path.parent).is_sweep:
            return Path(path.parent.name) / path.name
        return Path(path.name)

    def runs(self) -> list["RunDir"]:
        """Every run it names: the jobs of a sweep, or itself."""
        return self.jobs() if self.is_sweep else [self]

    # -- finding runs -------------------------------------------------------------------------
    @classmethod
    def find(cls, run: str, recordings_dir: str, name: str) -> "RunDir":
        """``run`` as a run or sweep directory (a .mcap/.rrd means its folder); empty = the newest
        run of ``name`` that recorded a demonstration (the whole sweep, when it is a sweep's job)."""
        if run:
            path = Path(run)
            found = cls(path.parent if path.suffix in (".mcap", ".rrd") else path)
            if not found.summary_file.is_file() and not found.is_sweep:
                raise RecordingError(f"{found.path}: not a run directory (no run.json) nor a sweep "
                                     f"(no */run.json); pass run=<dir of `workbench record`>")
            return found
        return cls.newest(Path(recordings_dir) / name)

    @classmethod
    def newest(cls, base: Path) -> "RunDir":
        """The newest run below ``base`` with a demonstration (or the sweep it is a job of)."""
        runs = [cls(p.parent) for p in base.rglob("run.json")] if base.is_dir() else []
        runs = sorted((r for r in runs if r.has_demos()), key=lambda r: r.summary_file.stat().st_mtime)
        if not runs:
            raise RecordingError(f"{base}: no run with a demonstration (no run.json below it lists one); "
                                 f"record one with `workbench record`, or pass run=<dir>")
        sweep = cls(runs[-1].path.parent)
        return sweep if sweep.is_sweep else runs[-1]
