"""The precision cell's operator (seed 001, Algorithm 1): a person steps the manipulators and sets
the selective attention; the workbench records the attended state variables.

Algorithm 1, as the console runs it: before each operation the attention is checked; if it is not
the open segment's, that segment closes and a new one opens (its action class from the attention,
Fig. 2b), and the state before the operation is read as its step t = 0. After each operation the
state is read again (t + 1). The controllers a_i are the manipulators, grippers and dispensers the
operator used in the segment, in the cell's order; its image features are of the objects
``teleop.objects`` names for the manipulator operated first.

The class attributes are what the experiment's ``TeleopKit`` takes: the attention keys 1-8 / 0
(``keys.KEYS``), the variables they toggle and the console's selective attention panel.
"""

from __future__ import annotations

from workbench.experiments.precision.actions import IMAGE, action_class
from workbench.experiments.precision.attention import AttentionLog, Stage
from workbench.experiments.precision.keys import ATTENTION, KEYS, STRIP
from workbench.experiments.precision.teacher import (
    TASKS,
    VIEWS,
    encoders,
    sensor_reading,
    view_images,
    wait_for,
    world_force,
)
from workbench.teleop.operator import JOGS, GuardStop, Operator, Refused
from workbench.vision.objects import TwoViews


def attention_panel(s: dict, sel: dict) -> str:
    """The console's panel: the attention flags, the action class they select, the open segment."""
    chosen = set(sel["attention"])
    flags = "  ".join(f"{i + 1}:{'[reverse]' + v + '[/reverse]' if v in chosen else v}" for i, v in enumerate(ATTENTION))
    try:
        cls = action_class(chosen) if chosen else "none"
    except ValueError:
        cls = "[red]invalid[/red]"
    seg = s.get("segment")
    open_text = (f"segment {seg['index']} {seg['name']} ({seg['action_class']}), {seg['steps']} steps, "
                 f"controllers {','.join(seg['controllers']) or '-'}") if seg else "no segment open"
    pending = seg is not None and tuple(seg["attention"]) != tuple(sel["attention"])
    return (f"[b]selective attention[/b] (Algorithm 1)\n  {flags}\n  class: {cls}"
            f"{'  (opens a new segment at the next operation)' if pending else ''}\n"
            f"  {open_text}\n  segments: {s.get('segments', 0)}")


class PrecisionOperator(Operator):
    capture = None  # set by the teacher: renders and records the microscopes
    # what the experiment's TeleopKit takes
    KEYS, ATTENTION, STRIP, PANEL = KEYS, ATTENTION, STRIP, staticmethod(attention_panel)

    def __init__(self, cell, cfg, layout, selection, tick, emit):
        super().__init__(cell, cfg.teleop, layout, selection, tick, emit)
        self.log = AttentionLog(emit, lambda: cell.time)
        self.vision = TwoViews([cell.cameras[v] for v in VIEWS]) if all(v in cell.cameras for v in VIEWS) else None
        self.world_tare = sensor_reading(cell) if "m3" in cell.manipulators else None
        self.task = TASKS.get(cfg.precision.task, ())
        self.used: list[str] = []  # controllers of the open segment
        self.order = self._controller_order()

    def _controller_order(self) -> list[str]:
        c = self.cell
        grippers = [m.gripper.cfg.name for m in c.manipulators.values() if m.gripper is not None]
        return list(c.manipulators) + grippers + list(c.dispensers)

    # -- Algorithm 1 ----------------------------------------------------------------------------
    def _attend(self) -> None:
        """Open a segment if the attention is not the open one's; refuse if it selects no class."""
        attention = tuple(self.sel.attention)
        if not attention:
            raise Refused("set the selective attention first (keys 1-8): Algorithm 1 records only attended "
                          "state variables")
        if self.log.stage is not None and self.log.stage.attention == attention:
            return
        try:
            cls = action_class(attention)
        except ValueError as exc:
            raise Refused(str(exc)) from None
        objects = tuple(self.cfg.objects.get(self.sel.manipulator, ()))
        if cls == "image_feature_guided":
            if self.vision is None or len(objects) != 2:
                raise Refused(f"image feature attention needs the views {', '.join(VIEWS)} and objects 1 and 2 "
                              f"for {self.sel.manipulator}: teleop.objects.{self.sel.manipulator} = [object 1, object 2]")
            self.vision.start(self.cell.parts[objects[0]], self.cell.parts[objects[1]])
        index = self.log.segment + 1
        planned = self.task[index] if index < len(self.task) else None
        name = planned.name if planned is not None and planned.action_class == cls else cls.replace("_", " ")
        self.log.attend(Stage(name, attention, (), objects))
        self.used = []
        self._record()

    def _use(self, controller: str) -> None:
        if controller not in self.used:
            self.used.append(controller)
            self.log.use(sorted(self.used, key=self.order.index))

    def _active(self) -> str:
        """The manipulator whose position is ξm: the segment's first manipulator, else the selected one."""
        return next((c for c in self.log.stage.controllers if c in self.cell.manipulators), self.sel.manipulator)

    def _record(self) -> None:
        attention, values = self.log.stage.attention, {}
        if set(attention) & set(IMAGE):
            read = self.vision.read(view_images(self.cell, self.capture))
            if read is None:
                self.emit("/log", {"level": "WARNING", "name": "workbench.teleop",
                                   "message": "the vision lost the objects: no state recorded for this step"})
                return
            values |= read
        if "m" in attention:
            values["m"] = (encoders(self.cell.manipulators[self._active()]) * 1e-3).tolist()
        if "f" in attention:
            values["f"] = world_force(self.cell, self.world_tare).tolist()
        if "grip" in attention:
            values["grip"] = [float(self.gripper().closed) if self.gripper() is not None else 0.0]
        if "glue" in attention:
            values["glue"] = [sum(d.volume for d in self.cell.dispensers.values())]
        self.log.state(values)

    # -- operations -----------------------------------------------------------------------------
    def operate(self, command: str) -> str:
        try:
            before = self._check(command)
            self._attend()
        except Refused as exc:
            return str(exc)
        self.operations += 1
        message = ""
        try:
            self.begin()
            message = self._run(command, before)
        except GuardStop as exc:
            self.halt()
            message = str(exc)
        self._record()
        return message

    def _check(self, command: str):
        """What the operation needs, checked before anything is recorded."""
        if command in JOGS:
            target, why = self.axis_target(JOGS[command])
            if why:
                raise Refused(why)
            return target
        if command == "gripper" and self.gripper() is None:
            raise Refused(f"{self.sel.manipulator} has no gripper")
        if command == "toggle_io" and not self.sel.io:
            raise Refused("this cell has no IO to switch")
        return None

    def _run(self, command: str, target) -> str:
        cell, name = self.cell, self.sel.manipulator
        if command in JOGS:
            cell.manipulators[name].move(speed_scale=self.cfg.speed / 100.0, **{self.sel.axis: target})
            self._use(name)
            wait_for(cell, self.guarded, [name], self.cfg.settle)
        elif command == "gripper":
            gripper = self.gripper()
            gripper.open() if gripper.closed else gripper.close()
            self._use(gripper.cfg.name)
            for _ in range(int(2.0 / cell.dt)):
                if gripper.done:
                    break
                self.guarded()
            self.run_for(self.cfg.settle)
        elif command == "toggle_io":
            self._toggle(self.sel.io)
            self.run_for(self.cfg.settle)
        elif command == "wait":
            self.run_for(self.cfg.wait)
        return ""

    def _toggle(self, io: str) -> None:
        cell = self.cell
        if io in cell.fixtures:
            fixture = cell.fixtures[io]
            fixture.release() if fixture.closed else fixture.clamp()
        elif io in cell.dispensers:
            cell.dispensers[io].on = not cell.dispensers[io].on
            self._use(io)
        elif io in cell.switches:
            cell.switches[io] = not cell.switches[io]
        else:
            light = cell.lights[io.removeprefix("light ")]
            light.set(0.0 if light.intensity > 0 else self.cfg.light)

    # -- status and end -------------------------------------------------------------------------
    def status(self) -> dict:
        stage = self.log.stage
        return {**super().status(), "segments": self.log.segment + 1,
                "segment": None if stage is None else {"index": self.log.segment, "name": stage.name,
                                                       "action_class": stage.action_class,
                                                       "attention": list(stage.attention), "steps": self.log.t,
                                                       "controllers": list(stage.controllers)}}

    def finish(self) -> dict:
        self.log.close()
        return {"segments": self.log.segment + 1, "operations": self.operations}

