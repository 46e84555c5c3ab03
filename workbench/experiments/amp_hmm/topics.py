"""The topics of the AMP experiment (seed 000): the executed instructions.

A plug-in topic table (entry point ``workbench.topics``: ``amp_hmm``); see
``workbench.record.topics``.
"""

from __future__ import annotations

import rerun as rr

from workbench.record.topics import JsonKind, TopicSpec, entity, flatten

AMP_MOTION = "/amp/motion"  # Rerun entity of the /amp/instruction motion numbers


class AmpInstructionKind(JsonKind):
    """payload: one executed AMP instruction, logged when it ends (see FIELDS); times in sim s."""

    FIELDS = {"index": "integer", "line": "integer", "source": "string", "motion": "integer",
              "name": "string", "args": "object", "start": "number", "end": "number",
              "outcome": "string", "skill": "string", "part": "string", "result": "object",
              "error": "string"}
    NUMERIC = ("index", "line", "motion", "start", "end")
    LEVELS = {"ok": "INFO", "timeout": "WARN", "failed": "ERROR"}
    text_log = True
    plot = ("AMP motion", AMP_MOTION)  # an AMP demo's blueprint gains the motion plot

    def __init__(self):
        props = {k: {"type": t} for k, t in self.FIELDS.items()}
        props["outcome"]["enum"] = list(self.LEVELS)
        props["motion"].update(minimum=1, maximum=12)
        super().__init__("workbench.AmpInstruction", {"type": "object", "properties": props,
                                                      "required": list(self.FIELDS)})

    def rows(self, payload):
        """The numbers of the instruction, ``ok`` (1/0) and the numeric fields of its result."""
        return {**{k: float(payload[k]) for k in self.NUMERIC}, "ok": float(payload["outcome"] == "ok"),
                **flatten(payload.get("result") or {}, "result")}

    def to_rerun(self, rec, topic, payload, first):
        args = " ".join(f"{k}={({True: 'on', False: 'off'}[v] if isinstance(v, bool) else v)}"
                        for k, v in payload["args"].items() if v is not None)
        label = "/".join(x for x in (payload["part"], payload["skill"]) if x) or "-"
        text = (f"#{payload['index']} M{payload['motion']} {payload['name']} {args}".rstrip()
                + f" [{label}] {payload['outcome']}" + (f": {payload['error']}" if payload["error"] else ""))
        rec.log(entity(topic), rr.TextLog(text, level=self.LEVELS.get(payload["outcome"], "WARN")))
        # the motion sequence as a staircase: each value holds back to the previous instruction's end
        if first:
            rec.log(AMP_MOTION, rr.SeriesLines(names=["motion"], interpolation_mode="StepBefore"), static=True)
        rec.scalars(AMP_MOTION, [payload["motion"]])


TOPICS: tuple[TopicSpec, ...] = (
    TopicSpec("/amp/instruction", AmpInstructionKind(), "when an instruction ends", "s (sim time)",
              "executed AMP instruction: index, line, source, motion, name, args, start, end, outcome, "
              "skill, part, result, error (Rerun: text log + `/amp/motion` step plot)"),
)
