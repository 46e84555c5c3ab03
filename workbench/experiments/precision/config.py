"""Seed 001's config nodes: the teachers of Algorithm 1 (`precision`) and its keys of `demo`, `learn`
and `evaluate`."""

from __future__ import annotations

from dataclasses import dataclass, field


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
class PrecisionSkillConfig:
    """`demo` keys of seed 001."""

    skill: str = ""  # precision: execute this learned skill (a models/skill directory) instead of a teacher


@dataclass
class PrecisionLearnConfig:
    """`learn` keys of seed 001: the dynamical systems' learner, their Gaussians and those of the coupled
    inferences."""

    ds: str = "seds"  # the actions' stable DS learner: seds (the paper's) | lpvds (workbench.learn.lpvds)
    ifds_components: int = 3  # image feature dynamical system (section VII.B.2: K = 3)
    fcm_components: int = 2  # force constrained motion (VII.B.4: K = 2)
    coupled_components: int = 3  # coupled state inference (K = 3)
    coupled_covariance: str = "paper"  # eq. 12: paper (squared weights, as printed) | total (law of total covariance)
    seds_max_iter: int = 500  # SEDS optimiser iterations (the paper's 500, objective mse); ds=seds only


@dataclass
class PrecisionEvaluateConfig:
    """`evaluate` keys of seed 001: executions of the learned skill by Algorithm 2 (recorded like
    demonstrations), the compliant motion controller and the insertion study."""

    executions: int = 3  # runs, from new start poses (demo numbers 1000 + i)
    stages: int = 0  # actions of the skill's FSM to run; 0 = all
    stop_threshold: float = 0.3  # ε: an image feature guided action stops when ||ξ(t+1) - ξ(t)|| < ε px
    stop_threshold_um: float = 1.0  # ε of force constrained actions, µm
    rest_window: int = 4  # readings: a force constrained motion is also at rest when its last readings lie within one encoder count (execution.at_rest); < 3 = off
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
