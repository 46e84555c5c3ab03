"""The experiment interface and its registry.

An experiment is one package (``workbench/experiments/<name>/`` or any installed package) with a
subclass of :class:`Experiment`, registered under the entry-point group ``workbench.experiments``
(``pyproject.toml``: ``[project.entry-points."workbench.experiments"]``), plus its presets
(``conf/experiment/<preset>.yaml``, or YAML files in the package's ``conf/`` folder). The apps find
an experiment by the ``demo.name`` of a config (``for_config``) and call only this interface, so
the generic layers never import an experiment's code nor branch on its name.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field, fields
from functools import cache
from importlib import metadata, resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, ClassVar, Iterable, Mapping, Sequence

from omegaconf import OmegaConf

from workbench.config import (Config, DemoConfig, ExportConfig, FileConfig, ReportConfig, ReproduceConfig, StageConfig,
                              renamed, schema)
from workbench.errors import ConfigError
from workbench.record.rundir import RunDir

if TYPE_CHECKING:
    from workbench.record.topics import TopicSpec
    from workbench.report.document import Block
    from workbench.report.run import Run

ENTRY_POINTS = "workbench.experiments"

TeacherFactory = Callable[[Any, Any, Path], Any]  # (cell, rng, stem) -> teacher with run(tick, phase, emit)


@dataclass
class TeleopKit:
    """What `workbench teleop` needs from an experiment: the cell kind it is demonstrated on, its
    keys beyond the generic ones (``workbench.teleop.keys.KEYS``), what they select, the console's
    panel of it, the operator of one demonstration and what happens before it starts. The app
    passes it to the session and the console (``workbench.teleop``), which never import an experiment."""

    kind: str  # the cell kind: the console's title, run.json's `teleop`, "unknown key ... for the <kind> cell"
    operator: Callable  # (cell, cfg, layout, selection, tick, emit, stem) -> workbench.teleop.operator.Operator
    prepare: Callable = lambda cell, cfg, rng: None  # before the operator starts (a start pose)
    keys: tuple[Any, ...] = ()  # its workbench.teleop.keys.Key-s, listed after the generic ones
    attention: tuple[str, ...] = ()  # the variables its attend_<variable> keys toggle, in this order
    skills: tuple[str, ...] = ()  # the labels its next_skill / previous_skill keys cycle through
    # (cell config) -> (manipulator -> jog axes, IO names); None = every manipulator's axes and the
    # cell's fixtures, dispensers, switches and lights (workbench.teleop.operator.cell_layout)
    layout: Callable | None = None
    # (session status, selection dict) -> the console's experiment panel (Rich markup): attention
    # flags and segment, or skill and part labels
    panel: Callable[[dict, dict], str] = lambda status, selection: ""
    strip: str = ""  # the console's key strip names these (Rich markup) after the keys it lists one by one


@dataclass(frozen=True)
class Verb:
    """A `workbench` verb an experiment adds: an app run with leading overrides."""

    app: str  # the Hydra app's module (e.g. workbench.apps.record)
    help: str
    overrides: tuple[str, ...] = ()  # put before the user's overrides
    positional: str | None = None  # the key a first argument without ``=`` sets


@dataclass(frozen=True)
class Protocol:
    """How `workbench reproduce` runs one preset: its stages in order and each stage's overrides at
    each size: ``quick`` (`make demo`: reduced, quick) and ``full`` (the paper's protocol; mostly
    the preset's own defaults). ``name``: the preset's ``name`` (its reports' folder), if not the preset's."""

    preset: str
    stages: tuple[str, ...] = ("record", "learn", "evaluate", "report")
    quick: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # stage -> its overrides
    full: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    name: str = ""
    cost: float = 1.0  # its wall time relative to the others' (measured): the costliest start first

    def __post_init__(self):
        for size in (self.quick, self.full):
            for stage in size:
                if stage not in self.stages:
                    raise ConfigError(f"{self.preset}.{stage}", f"not a stage of the protocol {self.stages}")
        if not self.name:
            object.__setattr__(self, "name", self.preset)

    def commands(self, size: str, run_dir: Path, reports_dir: Path) -> list[tuple[str, list[str]]]:
        """(stage, `workbench` arguments) of each stage at ``size``, recording into ``run_dir``."""
        overrides = self.quick if size == "quick" else self.full
        out = []
        for stage in self.stages:
            head = [f"experiment={self.preset}", f"hydra.run.dir={run_dir}"] if stage == "record" else [f"run={run_dir}"]
            if stage == "report":
                head.append(f"reports_dir={reports_dir}")
            out.append((stage, [stage, *head, *overrides.get(stage, ())]))
        return out


class Experiment:
    """One experiment: its teacher, config nodes, topics, learner, evaluation and report.

    Subclasses set the class attributes and override what they do; what they leave alone is a
    clear "this experiment has no ..." error (``learn``, ``evaluate``) or nothing (report hooks).
    """

    name: ClassVar[str]  # the registry key (the package name)
    demo: ClassVar[str]  # the `demo.name` its teacher answers to (`conf/demo/<file>.yaml` sets it)
    summary: ClassVar[str] = ""  # one line for `workbench experiments`
    # node -> dataclasses: keys added to a generic node (demo, learn, evaluate, cell), or a node of
    # its own (e.g. "amp"); `workbench.config.schema` composes them into one typed Config
    config: ClassVar[dict[str, Sequence[type]]] = {}
    conf_presets: ClassVar[tuple[str, ...]] = ()  # its presets in the workbench's conf/experiment/
    workflow_module: ClassVar[str] = ""  # the module of its heavy parts (see ``workflow``)

    def workflow(self):
        """Its heavy parts (simulator, learners, report), imported on first use, so that finding the
        experiments (`workbench --help`, `topics`, `experiments`) loads only their classes and configs."""
        return importlib.import_module(self.workflow_module)

    def verbs(self) -> dict[str, Verb]:
        """`workbench` verbs it adds (shortcuts to an app with its settings)."""
        return {}

    def topics(self) -> Sequence["TopicSpec"]:
        """The topics its teacher publishes beyond the cell's (in the topic table)."""
        return ()

    def teacher(self, cfg, demo: int) -> tuple[Any, TeacherFactory]:
        """The cell config demo ``demo`` runs on and a factory of its teacher."""
        raise NotImplementedError

    def learn(self, run_dir: Path, job) -> Path:
        """Fit the run's models (``job`` = the run's config with command-line overrides)."""
        raise ConfigError("demo.name", f"experiment {self.name!r} has nothing to learn")

    def evaluate(self, run_dir: Path, job) -> Path:
        raise ConfigError("demo.name", f"experiment {self.name!r} has nothing to evaluate")

    def report_sections(self) -> Sequence[Callable[["Run"], Iterable["Block"]]]:
        """Sections of its run report, after the header, demonstrations and topics."""
        return ()

    def sweep_sections(self) -> Sequence[Callable[[list[Path]], Iterable["Block"]]]:
        """Sections of a sweep report, given the sweep's job directories."""
        return ()

    def report_files(self, run_dirs: Sequence[Path], out_dir: Path) -> None:
        """Files written beside the report (e.g. a CSV of every run)."""

    def protocols(self) -> Sequence[Protocol]:
        """Its presets as `workbench reproduce` runs them (`make demo`, `make reproduce`)."""
        return ()

    def teleop(self) -> TeleopKit | None:
        """The teleoperation console's parts, or None when a person cannot demonstrate it."""
        return None

    def preset_names(self) -> list[str]:
        return [*self.conf_presets, *self.presets()]

    def presets(self) -> dict[str, Path]:
        """Experiment presets shipped inside the package (``<package>/conf/*.yaml``)."""
        package = type(self).__module__.rsplit(".", 1)[0]
        try:
            folder = resources.files(package) / "conf"
        except (ModuleNotFoundError, TypeError):
            return {}
        return {Path(p.name).stem: Path(str(p)) for p in folder.iterdir() if p.name.endswith(".yaml")} \
            if folder.is_dir() else {}


_registered: dict[str, Experiment] = {}


def register(experiment: Experiment) -> Experiment:
    """Add an experiment (entry points do this for installed ones); returns it."""
    for other in _registered.values():
        if other.name != experiment.name and other.demo == experiment.demo:
            raise ConfigError("demo.name", f"{experiment.name!r} and {other.name!r} both answer to {other.demo!r}")
    _registered[experiment.name] = experiment
    for cached in (_nodes, config_schema, stage_schema):  # a new experiment changes the schema
        cached.cache_clear()
    return experiment


@cache
def _discover() -> None:
    for ep in sorted(metadata.entry_points(group=ENTRY_POINTS), key=lambda e: e.name):
        cls = ep.load()
        if ep.name not in _registered:
            register(cls() if isinstance(cls, type) else cls)


def experiments() -> dict[str, Experiment]:
    """Every registered experiment by name."""
    _discover()
    return dict(sorted(_registered.items()))


def by_name(name: str) -> Experiment:
    found = experiments()
    if name not in found:
        raise ConfigError("experiment", f"unknown experiment {name!r}, expected one of: {', '.join(found)}")
    return found[name]


def for_demo(demo_name: str) -> Experiment:
    """The experiment whose teacher answers to ``demo.name``."""
    found = {e.demo: e for e in experiments().values()}
    if demo_name not in found:
        raise ConfigError("demo.name", f"got {demo_name!r}, expected one of: {', '.join(sorted(found))}")
    return found[demo_name]


def for_config(cfg) -> Experiment:
    return for_demo(str(cfg.demo.name))


def for_run(run_dir) -> Experiment:
    """The experiment a run (or a sweep's first job) was recorded by (its config's ``demo.name``)."""
    run = RunDir(run_dir)
    run = run.jobs()[0] if run.is_sweep else run
    config = run.config() or {}
    return for_demo(str((config.get("demo") or {}).get("name", DemoConfig.name)))


def teacher_for(cfg) -> Callable[[int], tuple[Any, TeacherFactory]]:
    """``demo -> (cell config, teacher factory)`` of the config's experiment (what the recorder runs)."""
    experiment = for_config(cfg)
    return lambda demo: experiment.teacher(cfg, demo)


def record(cfg, out_dir: Path) -> dict:
    """Record ``cfg.demos`` demonstrations of the config's experiment into ``out_dir`` (`workbench record`)."""
    from workbench.record.recorder import record_run  # deferred: the simulator loads only to record

    return record_run(cfg, Path(out_dir), teacher_for(cfg))


@cache
def _nodes() -> dict[str, tuple[type, ...]]:
    nodes: dict[str, list[type]] = {}
    for exp in experiments().values():
        for node, types in exp.config.items():
            nodes.setdefault(node, []).extend(types)
    return {k: tuple(v) for k, v in nodes.items()}


@cache
def config_schema() -> type:
    """The record config's dataclass: the generic ``Config`` with every experiment's keys."""
    return schema(Config, _nodes())


@cache
def stage_schema() -> type:
    nodes = {k: v for k, v in _nodes().items() if k in ("learn", "evaluate")}
    return schema(StageConfig, nodes)


def structured(cfg=None):
    """An OmegaConf config on the full schema (with ``cfg``, a dict or config, merged on; a recorded
    config's renamed keys, ``workbench.config.RENAMED``, under their new names)."""
    base = OmegaConf.structured(config_schema())
    return base if cfg is None else OmegaConf.merge(base, renamed(cfg))


def schemas() -> dict[str, type]:
    """The structured configs the primary configs (``conf/*.yaml``) start from, by their ConfigStore
    names, and the ``schema`` of the groups whose YAML files merge onto one (``cell``, ``demo``)."""
    full = config_schema()
    node_types = {f.name: f.type for f in fields(full)}
    return {"record_schema": full, "cell/schema": node_types["cell"], "demo/schema": node_types["demo"],
            "report_schema": ReportConfig, "export_schema": ExportConfig, "stage_schema": stage_schema(),
            "file_schema": FileConfig,
            "reproduce_schema": ReproduceConfig}


def register_presets() -> None:
    """Store the experiments' packaged presets (``<package>/conf/*.yaml``) in Hydra's ConfigStore."""
    from hydra.core.config_store import ConfigStore

    cs = ConfigStore.instance()
    for exp in experiments().values():
        for preset, path in exp.presets().items():
            cs.store(group="experiment", name=preset, node=OmegaConf.load(path), package="_global_")


def register_configs() -> None:
    """Store the schemas and the packages' presets in Hydra's ConfigStore (the apps call this)."""
    from hydra.core.config_store import ConfigStore

    from workbench.record.rundir import claim_dir

    # ${claim_dir:PATH}: a new run folder (PATH, else PATH-1, PATH-2, ...), once per config and its sweep jobs
    OmegaConf.register_new_resolver("claim_dir", claim_dir, use_cache=True, replace=True)
    cs = ConfigStore.instance()
    for key, node in schemas().items():
        group, _, name = key.rpartition("/")
        cs.store(group=group or None, name=name, node=node)
    register_presets()
