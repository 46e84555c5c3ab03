"""The modular cell's teach pendant (seed 000): every operation is an AMP instruction (Table 1),
executed at once and recorded on ``/amp/instruction`` exactly as a script's, labelled with the
operator's ``@skill`` and ``teleop.part``; the demonstration is also saved as the AMP script
(``scripts/demo_NNN.amp``) that replays it, with a taught ``@point`` for every robot jog.

Jogs: the robot moves its TCP in x, y, z, yaw (RobotMove to a point taught one step on); the other
modules move their numbered axes (AxisMove, or ForceControlAxis with shift). ``g`` and ``o`` are
IO and LightSource; ``p``, ``e``, ``a``, ``r`` the image programs and adjustments (``keys.KEYS``).

The class attributes are what the experiment's ``TeleopKit`` takes: the pendant's keys, the skill
labels ``k`` / ``j`` cycle through, what the jog and IO keys select (``pendant_layout``: the robot's
TCP and the numbered axes, the AMP IO and lights) and the console's labels panel.
"""

from __future__ import annotations

from pathlib import Path

from workbench.experiments.amp_hmm import imaging
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.executor import Executor, InstructionFailed
from workbench.experiments.amp_hmm.keys import KEYS
from workbench.experiments.amp_hmm.language import Instruction, Point, Script
from workbench.teleop.operator import JOGS, GuardStop, Operator, Refused

ROBOT_AXES = ("x", "y", "z", "yaw")  # the modular cell's robot jogs its TCP in the world

FORCE_JOGS = {"force_plus": 1.0, "force_minus": -1.0}
PROGRAMS = {"tray_pose": ("ImageProcessing", {"program": "tray_pose"}),
            "pose_error": ("ImageProcessing", {"program": "pose_error"}),
            "adjust": ("AdjustWithResult", {}), "robot_adjust": ("RobotAdjusting", {})}


def pendant_layout(cell) -> tuple[dict[str, tuple[str, ...]], tuple[str, ...]]:
    """What the jog and IO keys select: the robot's TCP axes, the other modules' numbered axes
    (``cell.amp.axes``), the AMP IO devices and lights."""
    amp = cell.amp
    axes = {amp.robot: ROBOT_AXES}
    for where in amp.axes.values():
        name, axis = where.split("/")
        axes[name] = axes.get(name, ()) + (axis,)
    return axes, tuple(amp.io) + tuple(f"light {light}" for light in amp.lights)


def labels_panel(s: dict, sel: dict) -> str:
    """The console's panel: the @skill and @part labels and the instructions so far."""
    return (f"[b]labels[/b]\n  skill: {sel['skill'] or '-'} (k / j)\n  part: {s.get('part', '-')}\n"
            f"  instructions: {s.get('instructions', 0)}")


class PendantGuardStop(GuardStop, InstructionFailed):
    """The force limit stopped a jog: the executor records its instruction as failed."""


class PendantOperator(Operator):
    # what the experiment's TeleopKit takes
    KEYS, SKILLS, LAYOUT, PANEL = KEYS, SKILLS, staticmethod(pendant_layout), staticmethod(labels_panel)
    guard_stop = PendantGuardStop

    def __init__(self, cell, cfg, layout, selection, tick, emit, script: Path):
        super().__init__(cell, cfg.teleop, layout, selection, tick, emit)
        self.executor = Executor(cell, self.guarded, emit=lambda record: emit("/amp/instruction", record),
                                 timeout=cfg.amp.timeout)
        self.executor.target_part, self.executor.basal_part = "target", "basal"
        imaging.teach(self.executor, "target", "basal", cfg.amp.teach.measure_z)
        self.robot = cell.cfg.amp.robot
        self.numbers = {where: number for number, where in cell.cfg.amp.axes.items()}
        self.instructions: list[Instruction] = []
        self.script = script

    # -- instructions of the operations ---------------------------------------------------------
    def _instruction(self, command: str) -> Instruction:
        sel, speed = self.sel, self.cfg.speed
        if command in PROGRAMS:
            name, args = PROGRAMS[command]
        elif command in JOGS and sel.manipulator == self.robot:
            name, args = "RobotMove", {"point": self._teach_point(JOGS[command]), "speed": speed}
        elif command in JOGS or command in FORCE_JOGS:
            if sel.manipulator == self.robot:
                raise Refused("a force-guarded jog moves one numbered axis; the robot has none")
            target, why = self.axis_target(JOGS.get(command, FORCE_JOGS.get(command)))
            if why:
                raise Refused(why)
            number = self.numbers[f"{sel.manipulator}/{sel.axis}"]
            if command in JOGS:
                name, args = "AxisMove", {"axis": number, "position": round(target, 6), "speed": speed}
            else:
                low, high = self.cfg.force_band
                name, args = "ForceControlAxis", {"axis": number, "position": round(target, 6),
                                                  "force_min": low, "force_max": high, "speed": speed}
        elif command == "gripper":
            device = next((d for d, where in self.cell.cfg.amp.io.items() if where == sel.manipulator), None)
            if device is None:
                raise Refused(f"{sel.manipulator} has no gripper in cell.amp.io")
            name, args = "IO", {"device": device, "state": not self.gripper().closed}
        elif command == "toggle_io":
            name, args = self._switch(sel.io)
        else:
            raise Refused(f"{command}: not an operation of the teach pendant")
        return Instruction(name, args, line=len(self.instructions) + 1, skill=sel.skill, part=self.cfg.part)

    def _teach_point(self, sign: float) -> str:
        """A point one step on along the selected TCP axis, checked to be reachable; its name."""
        kin, robot = self.executor.kinematics, self.cell.manipulators[self.robot]
        q0 = [s.to_config_units(s.target) for s in robot.servos]
        pose = kin.pose(q0)
        pose[self.layout.axes[self.robot].index(self.sel.axis)] += sign * self.step_size()
        try:
            targets = kin.solve(pose[:3], pose[3], q0)
        except ValueError as exc:
            raise Refused(f"{self.robot}: {exc}") from None
        for axis, value in targets.items():
            servo = robot.servo(axis)
            if not servo.lower - 1e-9 <= value * servo.scale <= servo.upper + 1e-9:
                raise Refused(f"{self.robot}.{axis}: {value:.3f} is past its limits; the jog is refused")
        name = f"p{len(self.executor.points) + 1}"
        self.executor.points[name] = Point(tuple(round(float(v), 4) for v in pose[:3]), round(float(pose[3]), 4))
        return name

    def _switch(self, io: str) -> tuple[str, dict]:
        if io.startswith("light "):
            light = io.removeprefix("light ")
            on = self.cell.lights[self.cell.cfg.amp.lights[light]].intensity > 0
            return "LightSource", {"light": light, "intensity": 0.0 if on else self.cfg.light}
        where = self.cell.cfg.amp.io[io]
        if where in self.cell.manipulators:
            state = self.cell.manipulators[where].gripper.closed
        elif where in self.cell.fixtures:
            state = self.cell.fixtures[where].closed
        else:
            state = self.cell.switches[where]
        return "IO", {"device": io, "state": not state}

    # -- operations -----------------------------------------------------------------------------
    def operate(self, command: str) -> str:
        if command == "wait":
            self.run_for(self.cfg.wait)
            return ""
        try:
            instruction = self._instruction(command)
        except Refused as exc:
            return str(exc)
        self.operations += 1
        self.begin()
        record = self.executor.execute(instruction, len(self.instructions), str(self.script))
        self.instructions.append(instruction)
        if self.tripped:  # the executor recorded the instruction as failed; the axes must not go on
            self.halt()
        self.run_for(self.cfg.settle)
        return "" if record["outcome"] == "ok" else f"{record['outcome']}: {record['error']}"

    # -- status and end -------------------------------------------------------------------------
    def positions(self) -> dict[str, dict[str, float]]:
        out = super().positions()
        robot = self.cell.manipulators[self.robot]
        q, _ = robot.joint_positions()
        pose = self.executor.kinematics.pose([s.to_config_units(s.encoder(q[i])) for i, s in enumerate(robot.servos)])
        out[self.robot] = dict(zip(self.layout.axes[self.robot], (float(v) for v in pose)))
        return out

    def status(self) -> dict:
        return {**super().status(), "instructions": len(self.instructions), "skill": self.sel.skill,
                "part": self.cfg.part}

    def finish(self) -> dict:
        self.script.parent.mkdir(parents=True, exist_ok=True)
        self.script.write_text(Script(tuple(self.instructions), str(self.script), dict(self.executor.points)).text())
        return {"instructions": len(self.instructions), "script": str(self.script), "operations": self.operations}
