"""Algorithm 1's bookkeeping: the teacher's selective attention opens and closes skill segments,
and every step's attended state variables are recorded (`/demo/attention`, `/demo/segment`,
`/demo/state`)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from workbench.experiments.precision.actions import action_class


@dataclass(frozen=True)
class Stage:
    """One skill segment as the teacher demonstrates it: its abstract meaning (Fig. 7), the
    attended variables, the controllers it activates and, for image features, objects 1 and 2."""

    name: str
    attention: tuple[str, ...]
    controllers: tuple[str, ...]
    objects: tuple[str, ...] = ()
    action_class: str = field(init=False)

    def __post_init__(self):
        object.__setattr__(self, "action_class", action_class(self.attention))


class AttentionLog:
    """Opens a segment at each change of attention, records states, closes it at the next."""

    def __init__(self, emit, clock):
        self.emit, self.clock = emit, clock  # clock() -> sim time (s)
        self.segment = -1
        self.stage: Stage | None = None
        self.t = 0
        self._start = 0.0

    def attend(self, stage: Stage) -> None:
        if self.stage is not None and stage.attention == self.stage.attention:
            raise ValueError(f"stage {stage.name!r}: attention unchanged from {self.stage.name!r}, "
                             "so Algorithm 1 would not open a new segment")
        self.close()
        self.segment += 1
        self.stage, self.t, self._start = stage, 0, self.clock()
        common = {"segment": self.segment, "action_class": stage.action_class, "name": stage.name,
                  "controllers": list(stage.controllers)}
        self.emit("/demo/attention", {**common, "attention": list(stage.attention),
                                      "objects": {str(i + 1): o for i, o in enumerate(stage.objects)}})
        self.emit("/demo/segment", {"event": "open", **common, "start": self._start})

    def state(self, values: dict, **extra) -> None:
        """Record the attended variables (lists of numbers) at step t, then t += 1."""
        missing = set(self.stage.attention) - set(values)
        if missing:
            raise ValueError(f"stage {self.stage.name!r}: no value for attended {sorted(missing)}")
        self.emit("/demo/state", {"segment": self.segment, "t": self.t,
                                  **{k: [float(x) for x in values[k]] for k in self.stage.attention}, **extra})
        self.t += 1

    def use(self, controllers) -> None:
        """Set the open segment's controllers (Algorithm 1's a_i): a person's demonstration learns
        them as it goes; the close message carries the final ones."""
        self.stage = replace(self.stage, controllers=tuple(controllers))

    def close(self) -> None:
        if self.stage is None:
            return
        self.emit("/demo/segment", {"event": "close", "segment": self.segment, "action_class": self.stage.action_class,
                                    "name": self.stage.name, "controllers": list(self.stage.controllers),
                                    "start": self._start, "end": self.clock(), "steps": self.t})
        self.stage = None
