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
from dataclasses import dataclass
from pathlib import Path

import yaml

from workbench.errors import RecordingError

DEMO_FILE = re.compile(r"demo_(\d+)")  # demo_NNN (.mcap / .rrd): ``demo_stem``'s names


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

    def write_summary(self, summary: dict) -> None:
        """Replace run.json at once (a new file renamed over it): a kill or a full disk mid-write
        leaves the previous run.json whole."""
        tmp = self.summary_file.with_name(f".{self.summary_file.name}.{os.getpid()}.tmp")
        try:
            tmp.write_text(json.dumps(summary, indent=2))
            os.replace(tmp, self.summary_file)
        finally:
            tmp.unlink(missing_ok=True)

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
