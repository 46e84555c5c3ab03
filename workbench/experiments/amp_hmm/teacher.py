"""Scripted AMP teachers (seed 000): the script an engineer writes to assemble one part, skill by
skill, on the modular cell, with the variation real engineers show.

Each skill is a template of instructions; the seeded choices are the part's pose in the tray,
the order of independent single-axis moves (the modules a skill does not use get ready in
parallel, in any order), an optional gripper opening before the first move, a second avoidance
point, the order the lights are switched in and a second measure-and-adjust in alignment.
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
    parts["target"], parts["basal"] = target | keep("target"), basal | keep("basal")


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
        self.holder = "mjrm"  # who holds the part now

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

    # -- skills -------------------------------------------------------------------------------
    def grasp(self) -> None:
        t, skills = self.teach, self.part.skills
        if self.chance(self.cfg.p_open_first):
            self.add("IO manipulator off")
        self.add("IO fixture on")
        ready = [["AxisMove 1 0"], ["AxisMove 2 0"]]
        if "handover" in skills or "insert2" in skills:
            ready.append([f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}"])
        if "alignment" in skills:
            ready.append(["AxisMove 7 0"])
        self.shuffled(*ready)
        self.add("ImageProcessing tray_pose")
        self.add(f"RobotMove {self.point('tray_above', -260.0, 0.0, t.tray_above_z)}", "RobotAdjusting")
        tray_top = 12.0
        grip = self.tcp_z(tray_top, t.grip_depth)
        self.add(f"RobotMove {self.point('grip', 0.0, 0.0, grip, frame='vision')} speed={_fmt(t.approach_speed)}",
                 "IO manipulator on",
                 f"RobotMove {self.point('lift', 0.0, 0.0, t.tray_above_z, frame='vision')}")
        self.add(f"RobotMove {self.point('avoid', *t.avoid)}")
        if self.chance(self.cfg.p_second_avoid):
            self.add(f"RobotMove {self.point('avoid_alt', *t.avoid_alt)}")
        x, y = t.assembly_xy
        self.add(f"RobotMove {self.point('assembly_above', x, y, t.carry_z)}")
        if "handover" in skills or "alignment" in skills:
            bottom = t.measure_z
        else:  # straight on to an insertion: stop above the hole's entry
            bottom = self.basal_top + t.entry_gap + 2.0
        self.add(f"RobotMove {self.point('station', x, y, self.tcp_z(bottom, t.grip_depth))}")

    def handover(self) -> None:
        t = self.teach
        grip = self.tcp_z(t.measure_z, t.aemm_grip_depth)
        self.add("AxisMove 6 90")
        self.add(f"AxisMove 5 {self.aemm_axis(grip)} speed={_fmt(t.approach_speed)}", "IO aemm on",
                 "IO manipulator off")
        x, y = t.assembly_xy
        self.add(f"RobotMove {self.point('release_up', x, y, t.carry_z)}", f"RobotMove {self.point('avoid', *t.avoid)}")
        self.holder = "aemm"

    def alignment(self) -> None:
        t = self.teach
        self.shuffled([f"AxisMove 4 {_fmt(t.cam_in)}"], ["AxisMove 7 0"])
        lights = [f"LightSource upper {_fmt(t.light)}", f"LightSource lower {_fmt(t.light)}"]
        self.add(*(lights[::-1] if self.chance(self.cfg.p_light_order) else lights))
        self.add("ImageProcessing pose_error", "AdjustWithResult")
        if self.chance(self.cfg.p_remeasure):
            self.add("ImageProcessing pose_error", "AdjustWithResult")
        self.add("ImageProcessing pose_error", "LightSource upper 0", "LightSource lower 0")
        self.add(f"AxisMove 4 {_fmt(t.cam_out)}")

    def insert1(self) -> None:
        t = self.teach
        x, y = t.assembly_xy
        entry = self.basal_top + t.entry_gap
        if self.holder == "aemm":
            self.add(f"AxisMove 5 {self.aemm_axis(self.tcp_z(entry, t.aemm_grip_depth))}",
                     f"AxisMove 5 {self.aemm_axis(self.tcp_z(self.seated_bottom, t.aemm_grip_depth))} "
                     f"speed={_fmt(t.insert_speed)}", "IO aemm off",
                     f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}")
            return
        self.add(f"RobotMove {self.point('entry', x, y, self.tcp_z(entry, t.grip_depth))}",
                 f"RobotMove {self.point('seated', x, y, self.tcp_z(self.seated_bottom, t.grip_depth))} "
                 f"speed={_fmt(t.insert_speed)}", "IO manipulator off",
                 f"RobotMove {self.point('release_up', x, y, t.carry_z)}", f"RobotMove {self.point('avoid', *t.avoid)}")

    def insert2(self) -> None:
        """A tight fit pressed home by the AEMM's vertical axis under force control."""
        t = self.teach
        fmin, fmax = t.force_band
        x, y = t.assembly_xy
        entry = self.basal_top + t.entry_gap
        if self.holder == "mjrm":  # set the part on the entry, then the AEMM takes it from above
            self.add(f"RobotMove {self.point('entry', x, y, self.tcp_z(entry - t.entry_gap, t.grip_depth))} "
                     f"speed={_fmt(t.approach_speed)}")
            self.add("AxisMove 6 90", f"AxisMove 5 {self.aemm_axis(self.tcp_z(entry - t.entry_gap, t.aemm_grip_depth))}",
                     "IO aemm on", "IO manipulator off",
                     f"RobotMove {self.point('release_up', x, y, t.carry_z)}")
        press = self.tcp_z(self.seated_bottom - t.press_depth, t.aemm_grip_depth)
        self.add(f"ForceControlAxis 5 {self.aemm_axis(press)} {_fmt(fmin)} {_fmt(fmax)} speed={_fmt(t.insert_speed)}",
                 "IO aemm off", f"AxisMove 5 {self.aemm_axis(t.aemm_ready_z)}")
        if self.holder == "mjrm":
            self.add(f"RobotMove {self.point('avoid', *t.avoid)}")
        self.holder = "aemm"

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
