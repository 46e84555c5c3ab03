"""Seed 000's config nodes: the AMP teachers (`amp`), how AMP addresses a cell (`cell.amp`), and its
keys of `demo`, `learn` and `evaluate`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from omegaconf import MISSING

SKILLS = ("grasp", "handover", "alignment", "insert1", "insert2")  # seed 000, section III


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
    approach_gap: float = 3.0  # mm: an extra approach point this far above a grip or an entry
    back_off: float = 6.0  # mm the MJRM's fingers rise off the part in a handover before they take it again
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
    # the engineer's choices (probabilities), each visible in the motion numbers unless noted:
    p_open_first: float = 0.5  # grasp: opens the gripper before anything moves (5)
    p_approach: float = 0.3  # an extra approach point before a grip, a re-grip or an entry (1)
    p_regrasp: float = 0.2  # grasp: opens and closes the gripper again to seat the part (5 5)
    p_second_avoid: float = 0.3  # grasp, insert1: passes a second avoidance point (1)
    p_aemm_approach: float = 0.3  # handover, insert2: the AEMM comes down in two moves (3)
    p_lights_first: float = 0.0  # alignment: the lights go on before the CAM moves in (8 8 4 4; the
    #                              paper moves the CAM first: with both orders in the demonstrations a
    #                              left-to-right HMM generates neither, e.g. 4 4 9 10 with no light on)
    p_remeasure: float = 0.4  # alignment: measures and adjusts once more (9 10), again at most twice
    p_light_order: float = 0.5  # alignment: switches the lower light first (not visible: both 8)
    timeout: float = 30.0  # s, an instruction that runs longer fails
    teach: AmpTeachConfig = field(default_factory=AmpTeachConfig)


@dataclass
class AmpScriptConfig:
    """`demo` keys of seed 000."""

    script: str = ""  # amp: run this AMP script file instead of a teacher's (`workbench run-script`)


@dataclass
class AmpLearnConfig:
    """`learn` keys of seed 000: one HMM, GMR and LWR model per skill, fitted on the segments of a run."""

    # HMM states per skill; 0 = one per step of the skill's median demonstration (the paper's grasp
    # model: 11 states for 11-step sequences); never more than the longest demonstration
    n_states: int = 0
    max_jump: int = 1  # left-to-right band i -> i .. i + max_jump; 1 = the paper's A (i -> i, i + 1)
    n_iter: int = 200  # Baum-Welch iterations at most
    n_init: int = 10  # Baum-Welch runs from random starts; the most likely model is kept
    # GMR components per skill (the paper's K), capped by the data
    gmr_components: dict[str, int] = field(default_factory=lambda: {
        "grasp": 35, "handover": 13, "alignment": 20, "insert1": 7, "insert2": 10})
    lwr_bandwidth: float = 1.0  # steps, Gaussian kernel width of LWR
    generate: str = "greedy"  # HMM generation: greedy (eq. 8-10 + stall rule) | viterbi


@dataclass
class AmpEvaluateConfig:
    """`evaluate` keys of seed 000: BLEU of each method against the demonstrations, and the closed loop."""

    bleu_order: int = 4  # max n-gram order
    smoothing: str = "exp"  # none | floor | add-k | exp (sacrebleu)
    leave_one_part_out: bool = True
    # named options of the HMM (learn keys over the run's), refitted and scored beside the default
    variants: dict[str, dict[str, Any]] = field(default_factory=lambda: {
        "max_jump=2": {"max_jump": 2}, "n_states=11": {"n_states": 11}})
    closed_loop_seeds: int = 10  # gear-piece onto gear-shaft runs with the generated sequences
    closed_loop_part: str = "gear"  # the new part (of amp.parts, not in amp.order) they assemble
    # per skill, the motions it cannot do without (section III.A): binding refuses a generated
    # sequence that lacks one of them; the others are listed when left out, not refused
    essential: dict[str, list[int]] = field(default_factory=lambda: {
        "grasp": [1, 5, 9, 12],  # robot moves, gripper, tray image and the robot adjusting to it
        "handover": [3, 5, 7],  # the AEMM comes down, both grippers
        "alignment": [4, 8, 9, 10],  # CAM in, lights, image processing, adjust with the result
        "insert1": [1, 5],  # the MJRM moves the part down and releases it
        "insert2": [3, 7, 11]})  # the AEMM, its gripper, ForceControlAxis
    # fine-tuning (the paper's "after finetuning"): also run the bound script with the taught
    # instructions the generated sequences left out put back, reported beside the runs as generated
    finetune: bool = True


@dataclass
class AmpCellFields:
    """`cell.amp`: the AMP mapping of a cell (empty in cells that run no AMP scripts)."""

    amp: AmpCellConfig = field(default_factory=AmpCellConfig)
