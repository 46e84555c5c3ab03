"""Structured Hydra configs: the schema, defaults and documentation of every config group.

YAML files under ``conf/`` are merged onto these dataclasses, so a mistyped key or a value of
the wrong type fails at start-up with its full key (``cell.cameras.top.width``).
"""

from __future__ import annotations

from dataclasses import MISSING as MISSING_FIELD
from dataclasses import dataclass, field, fields, is_dataclass, make_dataclass
from typing import Any, Optional, Sequence, get_type_hints

from omegaconf import MISSING, OmegaConf


@dataclass
class RestConfig:
    # a loose part that lies still this long (s) on what it rests on is welded to it, their
    # contacts left out, until anything else comes within `margin`, a gripper holds it or a
    # fixture clamps (workbench.cell.rest); 0 = never: every contact stays in the solver
    after: float = 0.0
    speed: float = 0.05  # mm/s and deg/s: below both, the part lies still
    margin: float = 0.2  # mm around the part's bounding box that wakes it


@dataclass
class PhysicsConfig:
    dt: float = 0.001  # s; fixed time step (<= 1 ms for precise contacts)
    solver_iterations: int = 50
    erp: float = 0.2  # contact / friction error reduction
    gravity: float = 9810.0  # mm/s², pointing -z
    rest: RestConfig = field(default_factory=RestConfig)  # parts at rest (off by default)


@dataclass
class AxisConfig:
    type: str = "prismatic"  # prismatic | revolute
    axis: list[float] = field(default_factory=lambda: [1.0, 0.0, 0.0])  # in the parent link frame
    offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # mm, joint origin in parent
    limits: list[float] = field(default_factory=lambda: [-100.0, 100.0])  # mm or deg
    home: float = 0.0  # mm or deg
    max_velocity: float = 100.0  # mm/s or deg/s
    max_acceleration: float = 1000.0  # mm/s² or deg/s²
    resolution: float = 0.001  # mm or deg: command and encoder quantum
    stiffness: float = 2.0e4  # servo spring, mN/mm (= N/m) or mN·mm/rad
    damping_ratio: float = 1.0  # servo damper relative to critical
    max_force: float = 2.0e5  # mN or mN·mm, servo saturation
    mass: float = 0.5  # kg of the moving link
    size: list[float] = field(default_factory=lambda: [20.0, 20.0, 20.0])  # mm, link box (visual)
    color: list[float] = field(default_factory=lambda: [0.6, 0.6, 0.65, 1.0])


@dataclass
class FilterConfig:
    order: int = 2  # Butterworth low-pass order
    cutoff_hz: float = 30.0


@dataclass
class FTSensorConfig:
    name: str = "wrist"
    filter: FilterConfig = field(default_factory=FilterConfig)
    flange_size: list[float] = field(default_factory=lambda: [20.0, 20.0, 8.0])  # mm, the tool plate
    #                                                   when there is no gripper (e.g. a stage's top plate)


@dataclass
class GripperConfig:
    name: str = "gripper"
    stroke: float = 8.0  # mm each finger opens from the centre line
    finger_size: list[float] = field(default_factory=lambda: [4.0, 6.0, 20.0])  # mm
    palm_size: list[float] = field(default_factory=lambda: [30.0, 30.0, 8.0])  # mm
    # mm, the palm's box off the fingers' centre line: [x, 0, 0] with x > palm half length makes
    # a side-mounted gripper whose palm leaves the part's top free for another gripper (a handover)
    palm_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    grip_force: float = 5000.0  # mN per finger
    color: list[float] = field(default_factory=lambda: [0.25, 0.25, 0.28, 1.0])  # palm and fingers
    max_velocity: float = 20.0  # mm/s
    mass: float = 0.1  # kg per finger; the palm weighs the same


@dataclass
class WristConfig:  # a passive compliant wrist (workbench.cell.wrist)
    stiffness: float = 2.0e4  # mN·mm/rad about each of its two axes (0.5° takes 175 mN·mm: ~60 mN at 3 mm)
    damping_ratio: float = 1.0  # relative to critical


@dataclass
class ManipulatorConfig:
    base: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # mm, world position
    # deg, roll-pitch-yaw of the base: the chain hangs down its -z ([0, 0, 0], a gantry); [180, 0, 0]
    # makes it stand up from the table (a stage whose tool plate faces up)
    base_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    axes: dict[str, AxisConfig] = field(default_factory=dict)  # in chain order
    ft_sensor: Optional[FTSensorConfig] = None
    gripper: Optional[GripperConfig] = None
    wrist: Optional[WristConfig] = None  # a passive compliant wrist between the last axis and the palm


@dataclass
class CameraConfig:
    width: int = 320  # px
    height: int = 240  # px
    fov_y: float = 45.0  # deg, vertical field of view
    position: list[float] = field(default_factory=lambda: [250.0, -250.0, 250.0])  # mm
    target: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # mm
    up: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0])
    near: float = 10.0  # mm
    far: float = 2000.0  # mm
    rate: float = 10.0  # Hz; 0 = on demand (a teacher's or an execution's step captures it)
    encoding: str = "jpeg"  # jpeg | png
    jpeg_quality: int = 85
    noise_std: float = 0.0  # grey levels of Gaussian sensor noise
    renderer: str = "tiny"  # tiny | egl (where available; falls back to tiny)
    mount: str = ""  # a manipulator link frame (e.g. gantry/z): the camera moves with it, and
    #                  position/target/up are in that frame; "" = fixed in the world
    lights: list[str] = field(default_factory=list)  # the cell lights that illuminate it ([] = all)
    mirror: bool = False  # image flipped left-right (seen through a prism or mirror)
    supersample: int = 1  # antialiasing: rendered at this many times the size and area-averaged down
    #                      (TinyRenderer does not antialias: 1 = edges quantized to whole pixels)
    # depth of field (microscopes): sharp within depth_of_field / 2 of focus_distance (mm in front
    # of the lens, along the optical axis), Gaussian blur of blur_per_mm px sigma per mm beyond it
    focus_distance: float = 0.0  # 0 = everything sharp (no defocus blur)
    depth_of_field: float = 0.0  # mm
    blur_per_mm: float = 0.0  # px / mm


@dataclass
class LightConfig:
    direction: list[float] = field(default_factory=lambda: [0.3, -0.5, 1.0])  # towards the light
    intensity: float = 1.0  # 0 = off


@dataclass
class FixtureConfig:
    link: str = MISSING  # the manipulator link it sits on (e.g. mam/palm), or "table"
    parts: list[str] = field(default_factory=list)  # parts it may clamp
    clamped: bool = False  # clamps at the start (the parts then start fixed to it)


@dataclass
class DispenserConfig:
    tool: str = MISSING  # the part it dispenses through (a glue needle)
    rate: float = 20.0  # nl/s while on; the volume dispensed so far is on /io


@dataclass
class CellConfig:
    name: str = MISSING
    manipulators: dict[str, ManipulatorConfig] = field(default_factory=dict)
    cameras: dict[str, CameraConfig] = field(default_factory=dict)
    lights: dict[str, LightConfig] = field(default_factory=dict)
    fixtures: dict[str, FixtureConfig] = field(default_factory=dict)  # clamping fixtures (IO)
    # name -> {kind: peg|hole|block, ...}: checked against the parts catalog when the cell is
    # built; a part set to null is left out (an experiment removing a cell's part)
    parts: dict[str, Any] = field(default_factory=dict)
    table_size: list[float] = field(default_factory=lambda: [400.0, 400.0, 10.0])  # mm
    switches: list[str] = field(default_factory=list)  # plain IO outputs (e.g. a screwdriver)
    dispensers: dict[str, Optional[DispenserConfig]] = field(default_factory=dict)  # glue dispensers (IO); null = left out


@dataclass
class RatesConfig:
    state: float = 100.0  # Hz: /tf, /joint_states, /io
    wrench: float = 500.0  # Hz: /wrench/<sensor>, /wrench/<sensor>/filtered


@dataclass
class RecordConfig:
    rates: RatesConfig = field(default_factory=RatesConfig)
    mcap: bool = True
    rerun: bool = True
    rerun_compact: bool = True  # compact each .rrd when it is closed (`rerun rrd optimize`, ~0.1 s a demo)
    chunk_size: int = 1024 * 1024  # bytes per zstd chunk in the MCAP file
    queue_size: int = 256  # samples buffered for the writer thread
    # where the cameras with a rate are rendered: process (a render process holding a mirror of the
    # cell, beside the simulation: the same images) | inline (in the simulation's process). Cameras
    # read on demand (rate 0, a teacher's capture) render in the simulation's process either way
    render: str = "process"


@dataclass
class TeleopConfig:
    """`workbench teleop`: a person demonstrates at the keyboard console in stepping mode (each key
    press is one operation, the cell runs only until it is done); the cell's own settings are in
    ``conf/teleop/<cell>.yaml``."""

    replay: str = ""  # a recording (.mcap) or key-script file: its keys replace the keyboard
    live: str = "serve"  # Rerun live view: serve (gRPC + web viewer on localhost) | connect | off
    connect_url: str = "rerun+http://127.0.0.1:9876/proxy"  # live=connect: a running viewer
    grpc_port: int = 9876  # live=serve
    web_port: int = 9090  # live=serve: the web viewer's page
    steps_mm: list[float] = field(default_factory=lambda: [0.001, 0.01, 0.1, 1.0])  # jog sizes, translations
    steps_deg: list[float] = field(default_factory=lambda: [0.001, 0.01, 0.1, 1.0])  # jog sizes, rotations
    step: int = 1  # index of the starting jog size in steps_mm / steps_deg
    # precision cell: each demonstration starts where a scripted one would (the task's seeded start
    # pose, precision.start_*: object 1 in view above object 2); false = the cell's home pose
    start_pose: bool = True
    settle: float = 0.05  # s the cell runs on after each operation, before the state is read
    wait: float = 0.25  # s one `wait` operation runs the cell (glue flows, a light settles)
    speed: float = 50.0  # % of an axis's max speed for a jog
    force_limit: float = 1.0  # N: a jog stops when any F/T sensor's force changes by more
    # precision cell: objects 1 and 2 of image feature attention, per manipulator operated
    objects: dict[str, list[str]] = field(default_factory=dict)
    # modular cell (teach pendant): labels of the recorded AMP instructions, and ForceControlAxis
    part: str = "target"  # the /amp/instruction part label
    force_band: list[float] = field(default_factory=lambda: [0.2, 6.0])  # N, a force-guarded jog
    light: float = 1.0  # intensity a light switches on to


@dataclass
class DemoConfig:
    """The teacher; each experiment adds its own keys (``Experiment.config["demo"]``)."""

    name: str = "pick_insert"  # the experiment whose teacher demonstrates: pick_insert | amp | precision


@dataclass
class LearnConfig:
    """`workbench learn`: the experiments' learners add their keys (``Experiment.config["learn"]``)."""


@dataclass
class EvaluateConfig:
    """`workbench evaluate`: the experiments add their keys (``Experiment.config["evaluate"]``)."""


@dataclass
class Config:
    name: str = "pick_insert"  # experiment name: recordings/<name>/, reports/<name>/
    seed: int = 0
    demos: int = 3  # demonstrations per run
    recordings_dir: str = "recordings"  # runs go to <recordings_dir>/<name>/<time>/ (was out_dir)
    # demonstrations recorded at once, each in its own process with its own writer, with the files
    # of one after another; 0 = the cores available, shared among the jobs a parallel launcher (or
    # `workbench reproduce`) runs at once (workbench.apps.jobs); 1 = one at a time in this process
    jobs: int = 0
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    cell: CellConfig = field(default_factory=CellConfig)
    demo: DemoConfig = field(default_factory=DemoConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    learn: LearnConfig = field(default_factory=LearnConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    teleop: TeleopConfig = field(default_factory=TeleopConfig)


@dataclass
class StageConfig:
    """`workbench learn` / `workbench evaluate` on a recorded run (or every job of a sweep). The
    run's own recorded config gives learn/evaluate settings; command-line overrides win."""

    run: str = ""  # a run or sweep directory; empty = newest run of `name`
    name: str = "pick_insert"
    recordings_dir: str = "recordings"  # where the newest run of `name` is looked for: <recordings_dir>/<name>/
    # evaluation runs (closed-loop seeds, skill executions, the insertion study's runs) made at
    # once, as `workbench record`'s jobs (its results the same as one after another)
    jobs: int = 0
    learn: LearnConfig = field(default_factory=LearnConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)


@dataclass
class ReportConfig:
    run: str = ""  # a run directory (or one .mcap); empty = newest run of `name`
    name: str = "pick_insert"
    recordings_dir: str = "recordings"  # where the newest run of `name` is looked for: <recordings_dir>/<name>/
    # a run's report goes to <reports_dir>/<experiment>/<run folder>/ (a sweep job's: <sweep>/<job>/),
    # a sweep's to <reports_dir>/<experiment>/<sweep folder>/ (was out_dir)
    reports_dir: str = "reports"
    keyframes: int = 6  # frames per camera in the grid


@dataclass
class ExportConfig:
    """`workbench export RUN`: a run's (or a sweep's) demonstrations as columnar files
    (``workbench.record.export``: frames.parquet, outcomes.parquet, images/, info.json)."""

    run: str = ""  # a run or sweep directory (or one of its .mcap); empty = newest run of `name`
    name: str = "pick_insert"
    recordings_dir: str = "recordings"
    format: str = "parquet"  # the only format so far
    export_dir: str = ""  # where the files go; empty = <run>/export/ (was out_dir)


@dataclass
class ReproduceConfig:
    """`workbench reproduce`: every experiment's protocols end to end (``Experiment.protocols``)."""

    size: str = "full"  # quick (`make demo`: every experiment at a reduced size) | full (the papers' protocols)
    presets: list[str] = field(default_factory=list)  # the presets to run, in this order; [] = all
    jobs: int = 0  # presets run at once (each its stages in order); 0 = the cores available
    recordings_dir: str = "recordings"  # the runs: <recordings_dir>/<preset>/reproduce_<size>_<time>/ (was out_dir)
    reports_dir: str = "reports"  # the reports: <reports_dir>/<name>/reproduce_<size>_<time>/


@dataclass
class FileConfig:
    file: str = MISSING  # path of a .mcap or .rrd
    web: bool = False  # view: serve the web viewer instead of opening a window


# keys renamed (old name -> new); a config recorded before (a run's .hydra/config.yaml) is read with
# its old keys under the new names (workbench.experiment.structured)
RENAMED = {"out_dir": "recordings_dir"}


def renamed(data: Any) -> Any:
    """A recorded config (a mapping) with the top-level keys of ``RENAMED`` under their new names."""
    if not any(old in data for old in RENAMED):
        return data
    out = OmegaConf.to_container(data) if OmegaConf.is_config(data) else dict(data)
    for old, new in RENAMED.items():
        if old in out:
            value = out.pop(old)
            out.setdefault(new, value)
    return out


def _same_default(f) -> Any:
    """A new field with ``f``'s default (a field object belongs to one dataclass)."""
    if f.default_factory is not MISSING_FIELD:
        return field(default_factory=f.default_factory)
    return field(default=f.default)


def extend(base: type, parts: Sequence[type]) -> type:
    """A dataclass named like ``base`` with its fields and then every field of ``parts`` (in order).

    Nodes the experiments add keys to (``demo``, ``learn``, ``evaluate``, ``cell``) are composed
    this way, so every key keeps its type, default and comment; a key declared twice is an error.
    ``__parts__`` names the classes it was made of (whose source holds the comments: `workbench.cli.keys`)."""
    if not parts:
        return base
    owner: dict[str, type] = {}
    specs = []
    for cls in (base, *parts):
        hints = get_type_hints(cls)
        for f in fields(cls):
            if f.name in owner:
                raise TypeError(f"{cls.__qualname__}.{f.name} is already declared by {owner[f.name].__qualname__}")
            owner[f.name] = cls
            specs.append((f.name, hints[f.name], _same_default(f)))
    return make_dataclass(base.__name__, specs, namespace={"__doc__": base.__doc__, "__parts__": (base, *parts)})


def schema(base: type, nodes: dict[str, Sequence[type]]) -> type:
    """``base`` with each of its nodes extended by ``nodes[node]``; every other key of ``nodes`` is
    added as a node of its own (one dataclass, e.g. an experiment's ``amp`` node)."""
    hints = get_type_hints(base)
    specs = []
    for f in fields(base):
        if f.name in nodes and is_dataclass(hints[f.name]):
            node = extend(hints[f.name], nodes[f.name])
            specs.append((f.name, node, field(default_factory=node)))
        else:
            specs.append((f.name, hints[f.name], _same_default(f)))
    own = [name for name in nodes if name not in {f.name for f in fields(base)}]
    for name in own:
        if len(nodes[name]) != 1:
            raise TypeError(f"config node {name!r} is declared by {len(nodes[name])} experiments")
        specs.append((name, nodes[name][0], field(default_factory=nodes[name][0])))
    return make_dataclass(base.__name__, specs, namespace={"__doc__": base.__doc__, "__parts__": (base,)})
