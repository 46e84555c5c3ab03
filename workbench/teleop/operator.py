"""What the operator's keys act on: the selection (manipulator, axis, jog step, IO, attention or
skill label), and the cell under stepping mode with its guard rails.

``Layout`` lists what can be selected, from the cell's config (so the console can show it before a
demonstration's cell exists) and the experiment's kit (its own jog axes and IO, the attention
variables and skill labels its keys select); ``Selection`` is the operator's choice, kept across
demonstrations and recorded at each start; ``Operator`` runs the operations on a cell, one key press
each: the cell runs until the operation is done and has settled, and then stands still until the
next key. An experiment subclasses it (its kit's ``operator`` makes one per demonstration).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

JOGS = {"jog_plus": 1.0, "jog_minus": -1.0}


class Refused(Exception):
    """An operation the console does not run (its message says why); nothing was recorded."""


class GuardStop(RuntimeError):
    """A jog stopped by a guard rail (the force limit)."""


def cell_layout(cell) -> tuple[dict[str, tuple[str, ...]], tuple[str, ...]]:
    """Every manipulator's axes, and the cell's IO: fixtures, dispensers, switches, lights."""
    axes = {name: tuple(m.axes) for name, m in cell.manipulators.items()}
    io = tuple(cell.fixtures) + tuple(n for n, d in cell.dispensers.items() if d is not None) + \
        tuple(cell.switches) + tuple(f"light {light}" for light in cell.lights)
    return axes, io


@dataclass(frozen=True)
class Layout:
    kind: str  # the kit's cell kind (TeleopKit.kind)
    axes: dict[str, tuple[str, ...]]  # manipulator -> its jog axes
    revolute: dict[str, tuple[bool, ...]]  # manipulator -> which axes turn (deg) rather than slide (mm)
    io: tuple[str, ...]  # the IO the `o` key switches
    attention: tuple[str, ...] = ()  # the variables the attend_<variable> keys toggle, in this order
    skills: tuple[str, ...] = ()  # the labels next_skill / previous_skill cycle through (and none)

    @classmethod
    def of(cls, kit, cell) -> "Layout":
        """What ``kit`` (a TeleopKit) selects on the cell of config ``cell``."""
        axes, io = (kit.layout or cell_layout)(cell)
        revolute = {}
        for name, names in axes.items():
            spec = cell.manipulators[name].axes
            revolute[name] = tuple(a == "yaw" or (a in spec and spec[a].type == "revolute") for a in names)
        return cls(kit.kind, axes, revolute, io, tuple(kit.attention), tuple(kit.skills))


@dataclass
class Selection:
    manipulator: str = ""
    axis: str = ""
    step: int = 1  # index into teleop.steps_mm / steps_deg
    io: str = ""
    attention: list[str] = field(default_factory=list)  # the attended variables (of layout.attention)
    skill: str = ""  # the skill label of what follows (of layout.skills; "" = none)

    def fit(self, layout: Layout, steps: int) -> "Selection":
        """Made valid for ``layout``: unknown names fall back to the first ones."""
        if self.manipulator not in layout.axes:
            self.manipulator = next(iter(layout.axes))
        if self.axis not in layout.axes[self.manipulator]:
            self.axis = layout.axes[self.manipulator][0]
        if self.io not in layout.io:
            self.io = layout.io[0] if layout.io else ""
        self.step = min(max(self.step, 0), steps - 1)
        self.attention = [a for a in layout.attention if a in self.attention]
        return self

    def as_dict(self) -> dict:
        return asdict(self)

    def revolute(self, layout: Layout) -> bool:
        return layout.revolute[self.manipulator][layout.axes[self.manipulator].index(self.axis)]

    def step_size(self, layout: Layout, teleop) -> float:
        """The jog step of the selected axis: deg for one that turns, else mm."""
        return float((teleop.steps_deg if self.revolute(layout) else teleop.steps_mm)[self.step])

    def select(self, command: str, layout: Layout, steps: int) -> bool:
        """Apply a selection command; False if ``command`` is not one."""
        names = list(layout.axes)
        if command in ("next_manipulator", "previous_manipulator"):
            self.manipulator = _cycle(names, self.manipulator, command.startswith("next"))
            self.axis = layout.axes[self.manipulator][0]
        elif command in ("next_axis", "previous_axis"):
            self.axis = _cycle(list(layout.axes[self.manipulator]), self.axis, command.startswith("next"))
        elif command in ("larger_step", "smaller_step"):
            self.step = min(max(self.step + (1 if command == "larger_step" else -1), 0), steps - 1)
        elif command == "next_io" and layout.io:
            self.io = _cycle(list(layout.io), self.io, True)
        elif command.startswith("attend_"):
            variable = command[len("attend_"):]
            chosen = set(self.attention) ^ {variable} if variable != "none" else set()
            self.attention = [a for a in layout.attention if a in chosen]
        elif command in ("next_skill", "previous_skill"):
            self.skill = _cycle(["", *layout.skills], self.skill, command == "next_skill")
        else:
            return False
        return True


def _cycle(items: list[str], current: str, forward: bool) -> str:
    i = items.index(current) if current in items else -1
    return items[(i + (1 if forward else -1)) % len(items)]


class Operator:
    """Operations on one demonstration's cell. Subclasses record them (Algorithm 1's states, or
    AMP instructions) and implement ``operate(command)``, which returns a message ("" = done)."""

    guard_stop: type[GuardStop] = GuardStop  # what a tripped guard raises (a subclass may also be its own failure)

    def __init__(self, cell, teleop, layout: Layout, selection: Selection, tick, emit):
        self.cell, self.cfg, self.layout, self.sel = cell, teleop, layout, selection
        self._tick, self.emit = tick, emit
        self.tare = {s.name: np.array(s.filtered[:3]) for s in cell.sensors()}
        self.start_force = 0.0  # of the jog under way: the guard trips only on a growing force
        self.tripped = False  # the guard stopped the jog under way
        self.operations = 0

    # -- the jog --------------------------------------------------------------------------------
    def step_size(self) -> float:
        return self.sel.step_size(self.layout, self.cfg)

    def unit(self) -> str:
        return "deg" if self.sel.revolute(self.layout) else "mm"

    def axis_target(self, sign: float) -> tuple[float, str]:
        """The selected axis's target one step on (mm or deg), and why it is refused ("" = it is not)."""
        m = self.cell.manipulators[self.sel.manipulator]
        servo = m.servo(self.sel.axis)
        target = servo.to_config_units(servo.target) + sign * self.step_size()
        low, high = servo.to_config_units(servo.lower), servo.to_config_units(servo.upper)
        if not low - 1e-9 <= target <= high + 1e-9:
            return target, (f"{self.sel.manipulator}.{self.sel.axis}: {target:.4f} {self.unit()} is past its limits "
                            f"[{low:g}, {high:g}]; the jog is refused")
        return target, ""

    # -- guard rails ----------------------------------------------------------------------------
    def force(self) -> float:
        """The largest change (N) of any F/T sensor's force since the demonstration started."""
        return max((float(np.linalg.norm(np.asarray(s.filtered[:3]) - self.tare[s.name])) * 1e-3
                    for s in self.cell.sensors()), default=0.0)

    def guarded(self) -> None:
        """One step of the cell; a force over teleop.force_limit that is still growing stops the jog."""
        self._tick()
        f = self.force()
        if f > self.cfg.force_limit and f > self.start_force + 1e-3:
            self.tripped = True
            raise self.guard_stop(f"force limit: {f:.3f} N > teleop.force_limit {self.cfg.force_limit:g} N; "
                            "the jog stopped")

    def begin(self) -> None:
        self.start_force, self.tripped = self.force(), False

    def halt(self) -> None:
        """The manipulators under way hold where they are now (not where their references had got
        to), and the cell settles."""
        for m in [m for m in self.cell.manipulators.values() if not all(s.done for s in m.servos)]:
            q, _ = m.joint_positions()
            for i, servo in enumerate(m.servos):
                servo.move_to(q[i])
        self.run_for(max(self.cfg.settle, 0.05))

    def run_for(self, seconds: float) -> None:
        for _ in range(int(round(seconds / self.cell.dt))):
            self._tick()

    # -- what the console shows -------------------------------------------------------------------
    def positions(self) -> dict[str, dict[str, float]]:
        out = {}
        for name, axes in self.layout.axes.items():
            m = self.cell.manipulators[name]
            q, _ = m.joint_positions()
            values = {a: m.servos[i].to_config_units(m.servos[i].encoder(q[i])) for i, a in enumerate(m.axis_names)}
            out[name] = {a: values[a] for a in axes if a in values}
        return out

    def wrench(self) -> dict[str, list[float]]:
        """Each F/T sensor's force (N) since the start, in its own axes."""
        return {s.name: ((np.asarray(s.filtered[:3]) - self.tare[s.name]) * 1e-3).tolist() for s in self.cell.sensors()}

    def io_state(self) -> dict[str, str]:
        out = {}
        for m in self.cell.manipulators.values():
            if m.gripper is not None:
                out[m.gripper.cfg.name] = ("closed" if m.gripper.closed else "open") + \
                    (f" ({m.gripper.grasped})" if m.gripper.grasped else "")
        out |= {n: "clamped" if f.closed else "open" for n, f in self.cell.fixtures.items()}
        out |= {n: f"{'on' if d.on else 'off'} {d.volume:.1f} nl" for n, d in self.cell.dispensers.items()}
        out |= {n: "on" if on else "off" for n, on in self.cell.switches.items()}
        out |= {f"light {n}": f"{light.intensity:g}" for n, light in self.cell.lights.items()}
        return out

    def status(self) -> dict:
        return {"axes": self.positions(), "wrench": self.wrench(), "io": self.io_state(),
                "operations": self.operations}

    def gripper(self):
        m = self.cell.manipulators[self.sel.manipulator]
        return m.gripper

    def operate(self, command: str) -> str:
        raise NotImplementedError

    def finish(self) -> dict:
        """The demonstration ends (finished, discarded or cut short): close what is open; its result."""
        return {}
