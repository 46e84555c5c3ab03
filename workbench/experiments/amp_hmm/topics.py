"""The topics of the AMP experiment (seed 000): the executed instructions.

A plug-in topic table (entry point ``workbench.topics``: ``amp_hmm``); see
``workbench.record.topics``.
"""

from __future__ import annotations

import rerun as rr

from workbench.record.topics import JsonKind, TopicSpec, entity, field, flatten, obj

AMP_MOTION = "/amp/motion"  # Rerun entity of the /amp/instruction motion numbers


# the arguments of every instruction (workbench.experiments.amp_hmm.executor: Executor._<name>)
ARGS = obj({"point": field("string", "taught point (RobotMove)"),
            "speed": field("number", "speed, % of the axis's maximum (optional)"),
            "axis": field("integer", "axis number (AxisMove, ForceControlAxis)"),
            "position": field("number", "axis target (mm or deg)"),
            "device": field("string", "I/O device (IO)"), "state": field("boolean", "I/O state (IO)"),
            "light": field("string", "light (LightSource)"), "intensity": field("number", "light intensity (0-1)"),
            "program": field("string", "image program: tray_pose or pose_error (ImageProcessing)"),
            "force_min": field("number", "lower end of the force band (N)"),
            "force_max": field("number", "upper end of the force band (N)")}, "the instruction's arguments")
# what the instructions return (each fills some of these)
RESULT = obj({"tcp_mm": field("array:number", "tool centre point after the move (mm)"),
              "position": field("number", "axis position reached (mm or deg)"),
              "holding": field("string", "what the gripper or fixture holds ('' for none)"),
              "on": field("boolean", "switch state"), "intensity": field("number", "light intensity set"),
              "moved": obj({a: field("number", f"new target of axis {a} (mm or deg)") for a in "123"},
                           "AdjustWithResult: the stage axes' new targets"),
              "peak_force_n": field("number", "peak contact force (N)"),
              "final_force_n": field("number", "contact force at the end (N)"),
              **{k: field("number", d) for k, d in {
                  "x_mm": "part position found, x (mm)", "y_mm": "part position found, y (mm)",
                  "yaw_deg": "part yaw found (deg)", "u": "match position in the image, u (px)",
                  "v": "match position in the image, v (px)", "angle_deg": "matched template angle (deg)",
                  "score": "match score", "dx_mm": "pose error, x (mm)", "dy_mm": "pose error, y (mm)",
                  "dyaw_deg": "pose error, yaw (deg)", "du": "pose error in the image, u (px)",
                  "dv": "pose error in the image, v (px)", "target_score": "target match score",
                  "basal_score": "basal part match score"}.items()}},
             "what the instruction returned (ImageProcessing: what it found)")

# the demo_end fields of an AMP demonstration (demo.AmpDemo.run) and of a closed-loop run
EVENT_FIELDS = {
    "part": field("string", "AMP: the part assembled"), "skills": field("array:string", "AMP: its skills"),
    "script": field("string", "AMP: the script run"), "instructions": field("integer", "AMP: instructions executed"),
    "completed": field("boolean", "AMP: every instruction ran ok"),
    "tray_xy_mm": field("array:number", "AMP: the part's position in the tray (mm)"),
    "tray_yaw_deg": field("number", "AMP: the part's yaw in the tray (deg)"),
    "placement_mm": field("array:number", "AMP: the basal part's placement error (mm)"),
    "placement_yaw_deg": field("number", "AMP: the basal part's placement yaw error (deg)"),
    "inserted": field("boolean", "seated and let go of"), "seated": field("boolean", "AMP: seated (90 % engaged)"),
    "still_held_by": field("string", "AMP: grippers still holding the target, comma-separated"),
    "released_at_depth_m": field("number", "AMP: depth where it was let go (m; absent: never let go)"),
    "depth_m": field("number", "insertion depth (m)"), "lateral_error_m": field("number", "lateral error (m)"),
    "yaw_error_deg": field("number", "AMP: yaw error against the basal part (deg)"),
    "failed_instruction": field("string", "AMP: the instruction that failed (absent: none)"),
    "operations": field("integer", "teleoperation: operator commands that moved something"),
}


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

    DESCRIPTIONS = {"index": "instruction number in the script", "line": "line in the script",
                    "source": "the script's file", "motion": "AMP motion number (1-12)",
                    "name": "instruction name", "start": "start (sim s)", "end": "end (sim s)",
                    "outcome": "ok, timeout or failed", "skill": "skill label ('' for none)",
                    "part": "part label ('' for none)", "error": "why it failed ('' when ok)"}

    def __init__(self):
        props = {k: field(t, self.DESCRIPTIONS[k]) for k, t in self.FIELDS.items() if t != "object"}
        props["outcome"]["enum"] = list(self.LEVELS)
        props["motion"].update(minimum=1, maximum=12)
        props["args"], props["result"] = ARGS, RESULT
        super().__init__("workbench.AmpInstruction", obj(props, "an executed AMP instruction",
                                                         required=list(self.FIELDS)))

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
