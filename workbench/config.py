"""Structured Hydra configs: the schema, defaults and documentation of every config group.

YAML files under ``conf/`` are merged onto these dataclasses, so a mistyped key or a value of
the wrong type fails at start-up with its full key (``cell.cameras.top.width``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING


@dataclass
class PhysicsConfig:
    dt: float = 0.001  # s; fixed time step (<= 1 ms for precise contacts)
    solver_iterations: int = 50
    erp: float = 0.2  # contact / friction error reduction
    gravity: float = 9810.0  # mm/s², pointing -z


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
    grip_force: float = 5000.0  # mN per finger
    max_velocity: float = 20.0  # mm/s
    mass: float = 0.1  # kg per finger; the palm weighs the same


@dataclass
class ManipulatorConfig:
    base: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # mm, world position
    # deg, roll-pitch-yaw of the base: the chain hangs down its -z ([0, 0, 0], a gantry); [180, 0, 0]
    # makes it stand up from the table (a stage whose tool plate faces up)
    base_rpy: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    axes: dict[str, AxisConfig] = field(default_factory=dict)  # in chain order
    ft_sensor: Optional[FTSensorConfig] = None
    gripper: Optional[GripperConfig] = None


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
    rate: float = 10.0  # Hz
    encoding: str = "jpeg"  # jpeg | png
    jpeg_quality: int = 85
    noise_std: float = 0.0  # grey levels of Gaussian sensor noise
    renderer: str = "tiny"  # tiny | egl (where available; falls back to tiny)
    mount: str = ""  # a manipulator link frame (e.g. gantry/z): the camera moves with it, and
    #                  position/target/up are in that frame; "" = fixed in the world


@dataclass
class LightConfig:
    direction: list[float] = field(default_factory=lambda: [0.3, -0.5, 1.0])  # towards the light
    intensity: float = 1.0  # 0 = off


@dataclass
class FixtureConfig:
    link: str = MISSING  # the manipulator link it sits on (e.g. mam/palm), or "table"
    parts: list[str] = field(default_factory=list)  # parts it may clamp


@dataclass
class CellConfig:
    name: str = MISSING
    manipulators: dict[str, ManipulatorConfig] = field(default_factory=dict)
    cameras: dict[str, CameraConfig] = field(default_factory=dict)
    lights: dict[str, LightConfig] = field(default_factory=dict)
    fixtures: dict[str, FixtureConfig] = field(default_factory=dict)  # clamping fixtures (IO)
    # name -> {kind: peg|hole, ...}: checked against the parts catalog when the cell is built
    parts: dict[str, Any] = field(default_factory=dict)
    table_size: list[float] = field(default_factory=lambda: [400.0, 400.0, 10.0])  # mm


@dataclass
class DemoConfig:
    name: str = "pick_insert"
    manipulator: str = "gantry"
    part: str = "peg"  # the part that is carried
    target: str = "hole"  # the part it is inserted into
    # seeded variation of the part's start pose: uniform half-ranges around its nominal pose
    start_jitter_xy: float = 15.0  # mm
    start_jitter_yaw: float = 20.0  # deg
    align_error_std: float = 0.15  # mm, demonstrator's lateral error at the hole
    safe_height: float = 70.0  # mm above the table for carrying
    approach_clearance: float = 15.0  # mm above a part before descending
    grip_depth: float = 8.0  # mm below the part top where the fingers close (< finger length / 2)
    insert_speed: float = 5.0  # mm/s
    insert_force: float = 3.0  # N, contact force that ends the insertion
    phase_timeout: float = 10.0  # s, a phase that runs longer fails the demo


@dataclass
class RatesConfig:
    state: float = 100.0  # Hz: /tf, /joint_states, /io
    wrench: float = 500.0  # Hz: /wrench/<sensor>, /wrench/<sensor>/filtered


@dataclass
class RecordConfig:
    rates: RatesConfig = field(default_factory=RatesConfig)
    mcap: bool = True
    rerun: bool = True
    chunk_size: int = 1024 * 1024  # bytes per zstd chunk in the MCAP file
    queue_size: int = 256  # samples buffered for the writer thread


@dataclass
class Config:
    name: str = "pick_insert"  # experiment name: recordings/<name>/, reports/<name>/
    seed: int = 0
    demos: int = 3  # demonstrations per run
    out_dir: str = "recordings"
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    cell: CellConfig = field(default_factory=CellConfig)
    demo: DemoConfig = field(default_factory=DemoConfig)
    record: RecordConfig = field(default_factory=RecordConfig)


@dataclass
class ReportConfig:
    run: str = ""  # a run directory (or one .mcap); empty = newest run of `name`
    name: str = "pick_insert"
    out_dir: str = "reports"
    recordings_dir: str = "recordings"
    keyframes: int = 6  # frames per camera in the grid


@dataclass
class FileConfig:
    file: str = MISSING  # path of a .mcap or .rrd
    web: bool = False  # view: serve the web viewer instead of opening a window


def register() -> None:
    cs = ConfigStore.instance()
    cs.store(name="record_schema", node=Config)
    cs.store(group="cell", name="schema", node=CellConfig)
    cs.store(group="demo", name="schema", node=DemoConfig)
    cs.store(name="report_schema", node=ReportConfig)
    cs.store(name="file_schema", node=FileConfig)
