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
    # mm, the palm's box off the fingers' centre line: [x, 0, 0] with x > palm half length makes
    # a side-mounted gripper whose palm leaves the part's top free for another gripper (a handover)
    palm_offset: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    grip_force: float = 5000.0  # mN per finger
    color: list[float] = field(default_factory=lambda: [0.25, 0.25, 0.28, 1.0])  # palm and fingers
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
    rate: float = 10.0  # Hz; 0 = on demand (a teacher's or an execution's step captures it)
    encoding: str = "jpeg"  # jpeg | png
    jpeg_quality: int = 85
    noise_std: float = 0.0  # grey levels of Gaussian sensor noise
    renderer: str = "tiny"  # tiny | egl (where available; falls back to tiny)
    mount: str = ""  # a manipulator link frame (e.g. gantry/z): the camera moves with it, and
    #                  position/target/up are in that frame; "" = fixed in the world
    lights: list[str] = field(default_factory=list)  # the cell lights that illuminate it ([] = all)
    mirror: bool = False  # image flipped left-right (seen through a prism or mirror)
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
class AmpCellConfig:
    """How AMP instructions (seed 000, Table 1) address the cell's modules; empty in cells that
    run no AMP scripts."""

    robot: str = ""  # the manipulator RobotMove / RobotAdjusting drive (the MJRM)
    axes: dict[int, str] = field(default_factory=dict)  # axis number -> <manipulator>/<axis>
    # IO device -> what it switches: manipulator, aemm -> a manipulator with a gripper;
    # fixture -> a fixture; screwdriver -> a switch
    io: dict[str, str] = field(default_factory=dict)
    lights: dict[str, str] = field(default_factory=dict)  # upper, lower -> cell light
    cameras: dict[str, str] = field(default_factory=dict)  # tray, upper, lower -> cell camera
    force_sensor: str = ""  # the manipulator whose F/T sensor ForceControlAxis reads (the MAM)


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
    amp: AmpCellConfig = field(default_factory=AmpCellConfig)


@dataclass
class DemoConfig:
    name: str = "pick_insert"  # pick_insert | amp
    script: str = ""  # amp: run this AMP script file instead of a teacher's (`workbench run-script`)
    skill: str = ""  # precision: execute this learned skill (a models/skill directory) instead of a teacher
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


SKILLS = ("grasp", "handover", "alignment", "insert1", "insert2")  # seed 000, section III


@dataclass
class AmpPartConfig:
    """One of seed 000's parts: its skills, the target part's shape and its basal part's fit."""

    skills: list[str] = MISSING  # in order, from SKILLS
    # peg: the target part is a peg going into the basal part's hole; ring: the target part is a
    # ring (a gear-piece) going down over the basal part, a shaft
    fit: str = "peg"
    shape: str = "cylinder"  # cylinder | box (square section: 90° symmetric, a square hole)
    radius: float = 4.0  # mm, of the peg or the shaft (half width for a box)
    length: float = 32.0  # mm, height of the target part (the peg's length, the ring's height)
    clearance: float = 0.1  # mm, diametral, of the fit
    chamfer: float = 0.4  # mm x 45° at the hole's entry
    depth: float = 12.0  # mm of engagement: the hole's depth, or the shaft's length
    wall: float = 4.0  # mm, a ring's wall
    placement_error: float = 0.3  # mm: the basal part lies within ± this of the MAM's centre
    placement_yaw_error: float = 0.0  # deg, likewise (box parts)
    color: list[float] = field(default_factory=lambda: [0.85, 0.7, 0.3, 1.0])


@dataclass
class AmpTeachConfig:
    """Teach-pendant positions of the modular cell (mm, deg, % of max speed), taught once."""

    tray_above_z: float = 120.0  # MJRM TCP height over the tray
    avoid: list[float] = field(default_factory=lambda: [-50.0, 60.0, 240.0, 0.0])  # avoidance point
    avoid_alt: list[float] = field(default_factory=lambda: [20.0, 40.0, 260.0, 0.0])  # a second one
    assembly_xy: list[float] = field(default_factory=lambda: [150.0, 0.0])  # the MAM's centre
    carry_z: float = 240.0  # MJRM TCP height while carrying over the assembly area
    measure_z: float = 145.0  # target part's bottom while the CAM images it (working distance)
    entry_gap: float = 1.0  # mm above the hole's entry where insertion starts
    grip_depth: float = 9.0  # MJRM TCP below the part's top (its fingers end flush with the top)
    aemm_grip_depth: float = 6.0  # AEMM TCP below the part's top (its palm 1 mm above the top)
    aemm_ready_z: float = 295.0  # AEMM TCP height while waiting (clear of the MJRM carrying a part)
    cam_in: float = 240.0  # axis 4 with the CAM's cameras on the assembly axis
    cam_out: float = 0.0
    light: float = 1.0  # LightSource intensity for imaging
    approach_speed: float = 30.0  # % for the last moves onto a part
    insert_speed: float = 10.0  # %
    force_band: list[float] = field(default_factory=lambda: [0.2, 6.0])  # N, ForceControlAxis
    press_depth: float = 0.0  # mm the AEMM presses past the seated position


@dataclass
class AmpDemoConfig:
    """Scripted AMP teachers (seed 000): demo i assembles part ``order[i % len(order)]``."""

    parts: dict[str, AmpPartConfig] = field(default_factory=dict)
    order: list[str] = field(default_factory=list)  # [] = parts in their listed order
    tray_jitter_xy: float = 8.0  # mm, part position in the tray (uniform ±)
    tray_jitter_yaw: float = 40.0  # deg, box parts (uniform ±)
    p_open_first: float = 0.5  # an engineer opens the gripper before moving (probabilities)
    p_second_avoid: float = 0.3  # passes a second avoidance point
    p_remeasure: float = 0.4  # measures and adjusts a second time in alignment
    p_light_order: float = 0.5  # switches the lower light first
    timeout: float = 30.0  # s, an instruction that runs longer fails
    teach: AmpTeachConfig = field(default_factory=AmpTeachConfig)


@dataclass
class PrecisionDemoConfig:
    """Scripted teachers of seed 001 (Algorithm 1): the teacher steps the robot and sets its
    selective attention; demos ``full_demos`` and later only demonstrate the pose alignment, from
    more widely varied starts (Fig. 8a's 7 + 7)."""

    task: str = "sleeve_cavity"  # sleeve_cavity (9 stages, Fig. 7) | coil_cylinder (align, insert) | sleeve_insertion
    full_demos: int = 7  # demos 0 .. full_demos-1 demonstrate the whole skill
    start_xy: float = 0.7  # mm, object 1's start offset from the target (uniform ±), full demos
    start_xy_wide: float = 1.0  # mm, the alignment-only demos
    start_offset: list[float] = field(default_factory=lambda: [0.0, 0.0])  # mm, mean lateral start offset
    start_gap: list[float] = field(default_factory=lambda: [1.2, 2.2])  # mm above object 2 (uniform)
    start_tilt: float = 1.2  # deg, object 2's tilt about x and y (uniform ±)
    start_attitude: float = 0.0  # deg, object 1's inclination relative to object 2 in each view (uniform ±), set by turning object 2
    target_gap: float = 1.0  # mm between object 1's end and object 2's end once aligned
    approach: str = "lateral_first"  # lateral_first (over object 2, then down) | descend_first (down, then in)
    gain: list[float] = field(default_factory=lambda: [0.25, 0.4])  # fraction of the error per step
    tilt_gain: list[float] = field(default_factory=lambda: [0.2, 0.35])
    max_step: float = 0.25  # mm per teacher step
    step_noise: float = 0.03  # relative noise of a step (the teacher's hand)
    tolerance: float = 0.004  # mm / deg: the teacher is satisfied within this
    max_steps: int = 80  # per stage
    insert_step: float = 0.1  # mm per step of a force-constrained insertion (at most; slower near the end)
    insert_depth: float = 0.05  # mm left between the sleeve's bottom and manipulator 3's plate
    lateral_force: float = 0.02  # N: above it the teacher corrects sideways during insertion
    axial_force: float = 0.2  # N: the insertion slows as the axial force grows, and backs off beyond it
    contact_force: float = 0.05  # N: the needle touches the module's top
    glue_volume: float = 10.0  # nl dispensed at the joint
    settle: float = 0.05  # s waited after each step before the state is read


@dataclass
class LearnConfig:
    """`workbench learn`: one model per skill and method, fitted on the segments of a run."""

    # HMM states per skill; 0 = one per step of the skill's median demonstration (the paper's grasp
    # model: 11 states for 11-step sequences); never more than the longest demonstration
    n_states: int = 0
    max_jump: int = 2  # left-to-right band: i -> i .. i + max_jump
    n_iter: int = 200  # Baum-Welch iterations at most
    # GMR components per skill (the paper's K), capped by the data
    gmr_components: dict[str, int] = field(default_factory=lambda: {
        "grasp": 35, "handover": 13, "alignment": 20, "insert1": 7, "insert2": 10})
    lwr_bandwidth: float = 1.0  # steps, Gaussian kernel width of LWR
    generate: str = "greedy"  # HMM generation: greedy (eq. 8-10 + stall rule) | viterbi
    # seed 001 (demo=precision): Gaussians of the dynamical systems and of the coupled inferences
    ifds_components: int = 3  # image feature dynamical system (section VII.B.2: K = 3)
    fcm_components: int = 2  # force constrained motion (VII.B.4: K = 2)
    coupled_components: int = 3  # coupled state inference (K = 3)
    seds_max_iter: int = 500  # SEDS optimiser iterations (the paper's 500, objective mse)


@dataclass
class EvaluateConfig:
    """`workbench evaluate`: BLEU of each method against the demonstrations, and the closed loop."""

    bleu_order: int = 4  # max n-gram order
    smoothing: str = "exp"  # none | floor | add-k | exp (sacrebleu)
    leave_one_part_out: bool = True
    closed_loop_seeds: int = 10  # gear-piece onto gear-shaft runs with the generated sequences
    closed_loop_part: str = "gear"  # the new part (of amp.parts, not in amp.order) they assemble
    # seed 001: executions of the learned skill by Algorithm 2 (recorded like demonstrations)
    executions: int = 3  # runs, from new start poses (demo numbers 1000 + i)
    stages: int = 0  # actions of the skill's FSM to run; 0 = all
    stop_threshold: float = 0.3  # ε: an image feature guided action stops when ||ξ(t+1) - ξ(t)|| < ε px
    stop_threshold_um: float = 1.0  # ε of force constrained actions, µm
    max_steps: int = 200  # per action
    perturb_step: int = 9  # at this step of the pose alignment object 2 is lifted suddenly (Fig. 9); -1 = never
    perturb_lift: float = 0.15  # mm
    position_gain: float = 1.0  # visual position controller: fraction of the image error per step
    attitude_gain: float = 1.0  # visual attitude controller
    # seed 001, force constrained actions: the compliant motion controller (eq. 13)
    stiffness_method: str = "proposed"  # Γ: proposed (eq. 14) | stiffness_profile (Ureche et al. 2015) | constant
    stiffness: float = 10.0  # mN/µm, Λ's diagonal (section VII.B.5)
    force_floor: float = 2.0  # mN: σ_f's floor in eq. 14, and the least force that counts as contact
    # the insertion study (experiment=insertion_stiffness, Table II): every method of stiffness_methods
    # under every attitude of attitudes, `executions` runs each; no attitudes = the skill's ordinary executions
    attitudes: list[str] = field(default_factory=list)  # settings to run (e.g. [A, B, C, D, E]); [] = no study
    attitude_settings: dict[str, list[float]] = field(default_factory=lambda: {  # object 1's [side, mid]
        "A": [90.0, 90.0], "B": [90.5, 90.5], "C": [89.5, 89.5], "D": [89.5, 90.5], "E": [90.5, 89.5]})  # deg
    stiffness_methods: list[str] = field(default_factory=lambda: ["proposed", "stiffness_profile", "constant"])
    attitude: list[float] = field(default_factory=list)  # this execution's setting (the study sets it); empty = as demonstrated
    force_limit: float = 1000.0  # mN: an insertion whose force exceeds it has failed (damaged parts)
    depth_tolerance: float = 0.05  # mm: an insertion succeeds when object 1 ends this close to its demonstrated depth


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
class Config:
    name: str = "pick_insert"  # experiment name: recordings/<name>/, reports/<name>/
    seed: int = 0
    demos: int = 3  # demonstrations per run
    out_dir: str = "recordings"
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    cell: CellConfig = field(default_factory=CellConfig)
    demo: DemoConfig = field(default_factory=DemoConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    amp: AmpDemoConfig = field(default_factory=AmpDemoConfig)
    precision: PrecisionDemoConfig = field(default_factory=PrecisionDemoConfig)
    learn: LearnConfig = field(default_factory=LearnConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    teleop: TeleopConfig = field(default_factory=TeleopConfig)


@dataclass
class StageConfig:
    """`workbench learn` / `workbench evaluate` on a recorded run (or every job of a sweep). The
    run's own recorded config gives learn/evaluate settings; command-line overrides win."""

    run: str = ""  # a run or sweep directory; empty = newest run of `name`
    name: str = "pick_insert"
    recordings_dir: str = "recordings"
    learn: LearnConfig = field(default_factory=LearnConfig)
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)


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
    cs.store(name="stage_schema", node=StageConfig)
    cs.store(name="file_schema", node=FileConfig)
