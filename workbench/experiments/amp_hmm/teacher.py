"""Scripted AMP teachers (seed 000): the script an engineer writes to assemble one part, skill by
skill, on the modular cell, with the variation real engineers show.

Each skill label is one procedure (section III.A, with the resolution of the paper's contradictions
that README states): the same template of instructions for every part that has the skill. The
seeded choices (``amp.p_*``) are the part's pose in the tray, the order of independent single-axis
moves, and optional steps an engineer adds: an early gripper opening, an extra approach point, a
re-grasp, a second avoidance point, the AEMM coming down in two moves, the lights on before the CAM
moves in, a second measure-and-adjust.
The teacher knows the cell as an engineer does: taught positions (``amp.teach``) and the parts'
drawings (``amp.parts``); where the part lies in the tray it leaves to the tray camera.
"""

from __future__ import annotations

import numpy as np

from workbench.cell.kinematics import Kinematics
from workbench.errors import ConfigError
from workbench.experiments.amp_hmm.config import SKILLS


def _fmt(v: float) -> str:
    return f"{v:.4f}".rstrip("0").rstrip(".")


FITS = ("peg", "ring")
TRAY_TOP = 12.0  # mm: the tray's top face, where a part's bottom lies
RIGID_WELDS = 100.0  # the target's and basal part's inertia_scale unless the cell config sets one
MAX_REMEASURES = 2  # alignment: measure-and-adjust at most three times in all


def reshape_cell(cell_cfg, part_cfg) -> None:
    """Give the cell's ``target`` (in the tray) and ``basal`` (on the MAM) parts this part's
    drawing (in place): a peg and a block with its hole, or a ring and a shaft."""
    parts = cell_cfg.parts
    keep = lambda name: {k: parts[name][k] for k in ("support", "position", "yaw") if k in parts[name]}  # noqa: E731
    peg = dict(kind="peg", shape=part_cfg.shape, radius=part_cfg.radius)
    hole = dict(kind="hole", radius=part_cfg.radius, clearance=part_cfg.clearance,
                segments=4 if part_cfg.shape == "box" else 24)
    if part_cfg.fit == "peg":
        target = peg | dict(length=part_cfg.length, mass=0.01, color=list(part_cfg.color))
        basal = hole | dict(depth=part_cfg.depth, wall=6.0, chamfer=part_cfg.chamfer, mass=0.05)
    elif part_cfg.fit == "ring":
        target = hole | dict(depth=part_cfg.length, wall=part_cfg.wall, chamfer=0.0, chamfer_bottom=part_cfg.chamfer,
                             mass=0.01, color=list(part_cfg.color))
        basal = peg | dict(length=part_cfg.depth, mass=0.05, color=[0.55, 0.57, 0.6, 1.0])
    else:
        raise ConfigError("amp.parts.<part>.fit", f"got {part_cfg.fit!r}, expected one of {', '.join(FITS)}")
    # welded (gripped, clamped) gram parts need rigid welds: Bullet lets a weld of a light part to a
    # heavy link turn ~0.3° under 50 mN (PartConfig.inertia_scale); a gear-shaft that tilts in its
    # clamp jams the 5 µm-clearance gear-piece
    rigid = lambda name: {"inertia_scale": parts[name].get("inertia_scale", RIGID_WELDS)}  # noqa: E731
    parts["target"] = target | keep("target") | rigid("target")
    parts["basal"] = basal | keep("basal") | rigid("basal")


class AmpTeacher:
    """Writes the script of one part: ``script()`` -> text (with ``@point`` lines for its points)."""

    def __init__(self, name: str, part, cfg, cell_cfg, rng: np.random.Generator):
        bad = [s for s in part.skills if s not in SKILLS]
        if bad or not part.skills or part.skills[0] != "grasp":
            raise ConfigError(f"amp.parts.{name}.skills", f"got {list(part.skills)}, expected skills of "
                              f"{', '.join(SKILLS)} starting with grasp")
        self.name, self.part, self.cfg, self.teach, self.rng = name, part, cfg, cfg.teach, rng
        self.aemm = Kinematics(cell_cfg.manipulators["aemm"])
        self.aemm_zero = self.aemm.forward([0.0] * len(self.aemm.axes))[0][2]  # AEMM TCP at axis 5 = 0
        self.mam_top = None  # set by the caller once the cell exists (the MAM plate's height)
        self.lines: list[str] = []
        self.points: dict[str, list[float]] = {}
        self.bottom: float | None = None  # mm: the part's bottom while the MJRM holds it at the station

    # -- helpers ------------------------------------------------------------------------------
    def chance(self, p: float) -> bool:
        return bool(self.rng.random() < p)

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def point(self, name: str, x: float, y: float, z: float, yaw: float = 0.0, frame: str = "world") -> str:
        self.points[name] = [x, y, z, yaw, frame]
        return name

    def shuffled(self, *groups: list[str]) -> None:
        """Independent single-axis moves, in an order of the engineer's choosing."""
        for i in self.rng.permutation(len(groups)):
            self.add(*groups[i])

    def aemm_axis(self, tcp_z: float) -> str:
        return _fmt(tcp_z - self.aemm_zero)

    # -- heights (mm) -------------------------------------------------------------------------
    @property
    def seated_bottom(self) -> float:
        return self.mam_top  # the hole runs through the basal part down to the MAM's plate

    @property
    def basal_top(self) -> float:
        return self.mam_top + self.part.depth

    def tcp_z(self, bottom: float, depth: float) -> float:
        """The TCP height of a gripper holding the part ``depth`` below its top, part bottom at ``bottom``."""
        return bottom + self.part.length - depth

    # -- skills: one procedure per label (section III.A; README "Demonstrations") ------------
    def grasp(self) -> None:
        """The MJRM takes the part from the tray (where the tray camera finds it) and carries it to
        the assembly area; meanwhile the fixture clamps the basal part, the MAM's axes get ready in
        any order ("the single-axis motion sequence in a certain module" is random, section III.A),
        then the AEMM's."""
        t = self.teach
        if self.chance(self.cfg.p_open_first):
            self.add("IO manipulator off")
        self.add("IO fixture on")
        self.shuffled(["AxisMove 1 0"], ["AxisMove 2 0"])
        self.add(f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}")
        self.add("ImageProcessing tray_pose")
        self.add(f"RobotMove {self.point('tray_above', -260.0, 0.0, t.tray_above_z)}", "RobotAdjusting")
        grip = self.tcp_z(TRAY_TOP, t.grip_depth)
        if self.chance(self.cfg.p_approach):  # an extra approach point just above the part
            self.add(f"RobotMove {self.point('grip_approach', 0.0, 0.0, grip + t.approach_gap, frame='vision')}")
        self.add(f"RobotMove {self.point('grip', 0.0, 0.0, grip, frame='vision')} speed={_fmt(t.approach_speed)}",
                 "IO manipulator on")
        if self.chance(self.cfg.p_regrasp):  # opens and closes again to seat the part in the fingers
            self.add("IO manipulator off", "IO manipulator on")
        self.add(f"RobotMove {self.point('lift', 0.0, 0.0, t.tray_above_z, frame='vision')}",
                 f"RobotMove {self.point('avoid', *t.avoid)}")
        if self.chance(self.cfg.p_second_avoid):
            self.add(f"RobotMove {self.point('avoid_alt', *t.avoid_alt)}")
        x, y = t.assembly_xy
        self.add(f"RobotMove {self.point('assembly_above', x, y, t.carry_z)}")
        if "handover" in self.part.skills or "alignment" in self.part.skills:
            bottom = t.measure_z
        else:  # straight on to an insertion: stop above the hole's entry
            bottom = self.basal_top + t.entry_gap + t.approach_gap
        self.bottom = bottom
        self.add(f"RobotMove {self.point('station', x, y, self.tcp_z(bottom, t.grip_depth))}")

    def aemm_take(self, bottom: float) -> None:
        """The AEMM comes down onto the part (bottom at ``bottom``) the MJRM holds and grips it."""
        t = self.teach
        grip = self.tcp_z(bottom, t.aemm_grip_depth)
        if self.chance(self.cfg.p_aemm_approach):  # fast to just above the part, then slowly onto it
            self.add(f"AxisMove 5 {self.aemm_axis(grip + t.approach_gap)}")
        self.add(f"AxisMove 5 {self.aemm_axis(grip)} speed={_fmt(t.approach_speed)}", "IO aemm on")

    def handover(self) -> None:
        """The part is handed over to the AEMM, whose gripper holds it on the assembly axis with its
        higher accuracy; the MJRM's fingers back off and take it again there (the same grip, now
        centred on the AEMM's axis); the AEMM lets go and rises."""
        t = self.teach
        x, y = t.assembly_xy
        held = self.tcp_z(self.bottom, t.grip_depth)
        self.add("AxisMove 6 90")
        self.aemm_take(self.bottom)
        self.add("IO manipulator off", f"RobotMove {self.point('back_off', x, y, held + t.back_off)}")
        if self.chance(self.cfg.p_approach):  # an extra approach point on the way back
            self.add(f"RobotMove {self.point('regrip_approach', x, y, held + t.approach_gap)}")
        self.add(f"RobotMove {self.point('regrip', x, y, held)} speed={_fmt(t.approach_speed)}",
                 "IO manipulator on", "IO aemm off", f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}")

    def alignment(self) -> None:
        """The CAM moves in, its lights go on, it measures the pose error of the two parts and the MAM
        removes it (up to three times, until the engineer is content), a last measurement checks it,
        lights off, the CAM moves out (section III.A: "First, the CAM is moved ... Second, the upper
        light source is opened ... Third, the 3-DOF MAM is adjusted")."""
        t = self.teach
        cam = [f"AxisMove 4 {_fmt(t.cam_in)}", "AxisMove 7 0"]
        lights = [f"LightSource upper {_fmt(t.light)}", f"LightSource lower {_fmt(t.light)}"]
        if self.chance(self.cfg.p_light_order):
            lights.reverse()
        self.add(*(lights + cam if self.chance(self.cfg.p_lights_first) else cam + lights))
        self.add("ImageProcessing pose_error", "AdjustWithResult")
        for _ in range(MAX_REMEASURES):
            if not self.chance(self.cfg.p_remeasure):
                break
            self.add("ImageProcessing pose_error", "AdjustWithResult")
        self.add("ImageProcessing pose_error", "LightSource upper 0", "LightSource lower 0")
        self.add(f"AxisMove 4 {_fmt(t.cam_out)}")

    def insert1(self) -> None:
        """The MJRM moves the part down into the basal part, releases it and leaves."""
        t = self.teach
        x, y = t.assembly_xy
        entry = self.basal_top + t.entry_gap
        if self.chance(self.cfg.p_approach):  # an extra approach point above the entry
            self.add(f"RobotMove {self.point('entry_approach', x, y, self.tcp_z(entry + t.approach_gap, t.grip_depth))}")
        self.add(f"RobotMove {self.point('entry', x, y, self.tcp_z(entry, t.grip_depth))}",
                 f"RobotMove {self.point('seated', x, y, self.tcp_z(self.seated_bottom, t.grip_depth))} "
                 f"speed={_fmt(t.insert_speed)}", "IO manipulator off",
                 f"RobotMove {self.point('release_up', x, y, t.carry_z)}", f"RobotMove {self.point('avoid', *t.avoid)}")
        if self.chance(self.cfg.p_second_avoid):
            self.add(f"RobotMove {self.point('avoid_alt', *t.avoid_alt)}")

    def insert2(self) -> None:
        """The AEMM takes the part from the MJRM (which leaves) and moves it down, adjusting its
        vertical position to keep the contact force in ``teach.force_band`` (ForceControlAxis), then
        releases it and rises."""
        t = self.teach
        fmin, fmax = t.force_band
        x, y = t.assembly_xy
        self.aemm_take(self.bottom)
        self.add("IO manipulator off", f"RobotMove {self.point('release_up', x, y, t.carry_z)}",
                 f"RobotMove {self.point('avoid', *t.avoid)}")
        entry = self.basal_top + t.entry_gap
        press = self.tcp_z(self.seated_bottom - t.press_depth, t.aemm_grip_depth)
        self.add(f"AxisMove 5 {self.aemm_axis(self.tcp_z(entry, t.aemm_grip_depth))}",
                 f"ForceControlAxis 5 {self.aemm_axis(press)} {_fmt(fmin)} {_fmt(fmax)} speed={_fmt(t.insert_speed)}",
                 "IO aemm off", f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}")

    def script(self) -> str:
        if self.mam_top is None:
            raise RuntimeError("AmpTeacher.mam_top: set the MAM plate height before writing the script")
        for skill in self.part.skills:
            self.add(f"@skill {skill}")
            getattr(self, skill)()
        head = [f"# {self.name}: {', '.join(self.part.skills)} (written by workbench.experiments.amp_hmm.teacher)",
                f"@part {self.name}"]
        head += [f"@point {n} {' '.join(_fmt(v) for v in p[:4])}" + (" vision" if p[4] == "vision" else "")
                 for n, p in self.points.items()]
        return "\n".join(head + self.lines) + "\n"
