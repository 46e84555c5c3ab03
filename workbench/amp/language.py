"""The assembly motion primitive (AMP) instruction set of seed 000, Table 1.

Eight instructions, twelve motion numbers: the number follows from the instruction and, for
AxisMove and IO, from which module's axis or IO it drives. Axes are numbered as in the paper:
1-3 the MAM (X, Y, θz), 4 and 7 the CAM, 5-6 the AEMM.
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


@dataclass(frozen=True)
class Script:
    instructions: tuple[Instruction, ...]
    source: str = "<string>"

    @property
    def motions(self) -> list[int]:
        """The script as its motion-number sequence (what the learners see)."""
        return [i.motion for i in self.instructions]

    def text(self) -> str:
        return "".join(i.text() + "\n" for i in self.instructions)

    def __len__(self) -> int:
        return len(self.instructions)

    def __iter__(self):
        return iter(self.instructions)
