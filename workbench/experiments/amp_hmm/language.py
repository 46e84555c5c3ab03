"""The assembly motion primitive (AMP) instruction set of seed 000, Table 1.

Eight instructions, twelve motion numbers: the number follows from the instruction and, for
AxisMove and IO, from which module's axis or IO it drives. Axes are numbered as in the paper:
1-3 the MAM (X, Y, θz), 4 and 7 the CAM, 5-6 the AEMM.

Each instruction may carry the part it works on and the skill it belongs to (script directives
``@part`` / ``@skill``); the recorded ``/amp/instruction`` messages keep both, so demonstrations
can be cut into per-skill segments (``workbench.experiments.amp_hmm.segment``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

# axis number -> motion number (AxisMove(1,2,3) = 2, AxisMove(5,6) = 3, AxisMove(4,7) = 4)
AXIS_MOTION = {1: 2, 2: 2, 3: 2, 5: 3, 6: 3, 4: 4, 7: 4}
# IO device -> motion number (manipulator = 5, fixture and screwdriver = 6, AEMM gripper = 7)
IO_MOTION = {"manipulator": 5, "fixture": 6, "screwdriver": 6, "aemm": 7}
LIGHTS = ("upper", "lower")
IMAGE_PROGRAMS = ("tray_pose", "pose_error")
MOTION_NAMES = {1: "RobotMove", 2: "AxisMove(1,2,3)", 3: "AxisMove(5,6)", 4: "AxisMove(4,7)",
                5: "IO(manipulator)", 6: "IO(fixture)", 7: "IO(AEMM)", 8: "LightSource",
                9: "ImageProcessing", 10: "AdjustWithResult", 11: "ForceControlAxis", 12: "RobotAdjusting"}
DIRECTIVES = ("part", "skill")  # `@part <name>`, `@skill <name>`; `-` clears
CLEAR = "-"
OUTCOMES = ("ok", "failed", "timeout")  # of an executed instruction (/amp/instruction)


@dataclass(frozen=True)
class Param:
    """One argument: a name, a type (int, float, name, choice, onoff) and whether it is needed."""

    name: str
    type: str
    required: bool = True
    choices: tuple[str, ...] = ()
    default: object = None

    def describe(self) -> str:
        if self.type == "choice":
            return "one of " + ", ".join(self.choices)
        return {"int": "an integer", "float": "a number", "name": "a name", "onoff": "on or off"}[self.type]


@dataclass(frozen=True)
class InstructionSpec:
    name: str
    params: tuple[Param, ...]
    doc: str

    def usage(self) -> str:
        parts = [f"<{p.name}>" if p.required else f"[{p.name}=...]" for p in self.params]
        return " ".join([self.name, *parts])


SPECS: dict[str, InstructionSpec] = {s.name: s for s in (
    InstructionSpec("RobotMove", (Param("point", "name"), Param("speed", "float", False)),
                    "move the robot (MJRM) to a taught point"),
    InstructionSpec("AxisMove", (Param("axis", "int"), Param("position", "float"), Param("speed", "float", False)),
                    "move one numbered axis to a position (mm or deg)"),
    InstructionSpec("IO", (Param("device", "choice", choices=tuple(IO_MOTION)), Param("state", "onoff")),
                    "switch an IO: a gripper closes on `on`, the fixture clamps, the screwdriver turns"),
    InstructionSpec("LightSource", (Param("light", "choice", choices=LIGHTS), Param("intensity", "float")),
                    "set a light source's intensity (0 = off)"),
    InstructionSpec("ImageProcessing", (Param("program", "choice", choices=IMAGE_PROGRAMS),),
                    "run an image processing program; its result feeds the adjusting instructions"),
    InstructionSpec("AdjustWithResult", (), "adjust the 3-DOF MAM by the last image processing result"),
    InstructionSpec("ForceControlAxis", (Param("axis", "int"), Param("position", "float"),
                                         Param("force_min", "float"), Param("force_max", "float"),
                                         Param("speed", "float", False)),
                    "move an axis while keeping the contact force (N) within [force_min, force_max]"),
    InstructionSpec("RobotAdjusting", (), "move the robot by the last image processing result"),
)}


@dataclass(frozen=True)
class Instruction:
    name: str
    args: dict = field(default_factory=dict)
    line: int = 0  # 1-based line in the script's source
    skill: str = ""  # one of workbench.config.SKILLS, or "" (none given)
    part: str = ""  # the part being assembled, or ""

    @property
    def motion(self) -> int:
        """The motion number of Table 1."""
        if self.name == "AxisMove":
            return AXIS_MOTION[self.args["axis"]]
        if self.name == "IO":
            return IO_MOTION[self.args["device"]]
        return {"RobotMove": 1, "LightSource": 8, "ImageProcessing": 9, "AdjustWithResult": 10,
                "ForceControlAxis": 11, "RobotAdjusting": 12}[self.name]

    def text(self) -> str:
        """The instruction as a script line (parse(text()) gives it back)."""
        spec = SPECS[self.name]
        out = [self.name]
        for p in spec.params:
            if p.name not in self.args or self.args[p.name] is None:
                continue
            value = self.args[p.name]
            value = ("on" if value else "off") if p.type == "onoff" else value
            out.append(str(value) if p.required else f"{p.name}={value}")
        return " ".join(out)

    def message(self, index: int, source: str, start: float, end: float, outcome: str = "ok",
                result: dict | None = None, error: str = "") -> dict:
        """The ``/amp/instruction`` payload of this instruction once executed (times: sim s); an
        optional argument left out (None) is not in ``args`` (JSON topics carry no nulls)."""
        if outcome not in OUTCOMES:
            raise ValueError(f"outcome: got {outcome!r}, expected one of {', '.join(OUTCOMES)}")
        args = {k: v for k, v in self.args.items() if v is not None}
        return {"index": int(index), "line": self.line, "source": str(source), "motion": self.motion,
                "name": self.name, "args": args, "start": float(start), "end": float(end),
                "outcome": outcome, "skill": self.skill, "part": self.part, "result": dict(result or {}),
                "error": error}


FRAMES = ("world", "vision")  # of a point: the world, or the part pose ImageProcessing tray_pose found


@dataclass(frozen=True)
class Point:
    """A taught robot point: TCP position (mm) and yaw (deg), in the world or, frame ``vision``,
    in the frame of the part found by ``ImageProcessing tray_pose`` (z stays absolute)."""

    xyz: tuple[float, float, float]
    yaw: float = 0.0
    frame: str = "world"

    def text(self, name: str) -> str:
        nums = " ".join(f"{v:.6g}" for v in (*self.xyz, self.yaw))
        return f"@point {name} {nums}" + (f" {self.frame}" if self.frame != "world" else "")


@dataclass(frozen=True)
class Script:
    instructions: tuple[Instruction, ...]
    source: str = "<string>"
    points: dict[str, Point] = field(default_factory=dict)  # `@point` lines, for RobotMove

    @property
    def motions(self) -> list[int]:
        """The script as its motion-number sequence (what the learners see)."""
        return [i.motion for i in self.instructions]

    def text(self) -> str:
        """The script as text: its ``@point`` lines, then the instructions with a ``@part`` /
        ``@skill`` line wherever they change."""
        lines, current = [p.text(n) for n, p in self.points.items()], {d: "" for d in DIRECTIVES}
        for i in self.instructions:
            for d in DIRECTIVES:
                value = getattr(i, d)
                if value != current[d]:
                    lines.append(f"@{d} {value or CLEAR}")
                    current[d] = value
            lines.append(i.text())
        return "".join(line + "\n" for line in lines)

    def __len__(self) -> int:
        return len(self.instructions)

    def __iter__(self):
        return iter(self.instructions)
