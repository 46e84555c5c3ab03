"""Seed 001's skill segments, read back from recordings (Algorithm 1): a demonstration's
``/demo/segment`` boundaries and ``/demo/attention`` settings, with the ``/demo/state`` rows of each
segment stacked into one (T, d) array per attended variable. The learners train on these only."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from workbench.errors import RecordingError
from workbench.record.reader import Recording
from workbench.record.rundir import RunDir


@dataclass
class SkillSegment:
    demo: int
    index: int  # segment (stage) index in the demonstration
    name: str  # abstract meaning (Fig. 7), e.g. "pose alignment"
    action_class: str
    controllers: tuple[str, ...]
    attention: tuple[str, ...]
    objects: dict = field(default_factory=dict)  # "1", "2" -> part
    states: dict = field(default_factory=dict)  # variable -> (T, d) array, rows = teacher steps
    cameras: dict = field(default_factory=dict)  # camera -> P (3 x 4, world mm -> px) at the start
    start: float = 0.0
    end: float = 0.0
    source: str = ""

    @property
    def steps(self) -> int:
        return len(next(iter(self.states.values()))) if self.states else 0


def projections(recording, t: float) -> dict[str, np.ndarray]:
    """Each recorded camera's projection matrix P = K [R | t] (world mm -> px) at sim time t: K
    from /camera/<name>/calibration, the pose from /tf (frame camera/<name>, OpenCV axes)."""
    K = {name: np.reshape(next(recording.messages(f"/camera/{name}/calibration")).payload["K"], (3, 3))
         for name in recording.cameras}
    pose = None
    for m in recording.messages("/tf"):
        if pose is None or m.time <= t:
            pose = {f: (np.asarray(pos) * 1e3, np.asarray(q)) for f, pos, q in m.payload}
        if m.time >= t:
            break
    out = {}
    for name, k in K.items():
        pos, q = pose[f"camera/{name}"]
        R = Rotation.from_quat(q).as_matrix()  # camera -> world
        out[name] = k @ np.c_[R.T, -R.T @ pos]
    return out


def segments(recording) -> list[SkillSegment]:
    """The skill segments of one recording (a ``Recording`` or the path of its .mcap), in order;
    only closed segments (a demonstration cut short loses its open one)."""
    if not isinstance(recording, Recording):
        with Recording.open(recording) as rec:
            return segments(rec)
    if "/demo/segment" not in recording.topics:
        return []
    demo = RunDir.demo_index(recording)
    attention = {m.payload["segment"]: m.payload for m in recording.messages("/demo/attention")}
    closed = {m.payload["segment"]: m.payload for m in recording.messages("/demo/segment")
              if m.payload["event"] == "close"}
    rows: dict[int, list[dict]] = {}
    for m in recording.messages("/demo/state"):
        rows.setdefault(m.payload["segment"], []).append(m.payload)
    out = []
    for index in sorted(closed):
        if index not in attention:
            raise RecordingError(f"{recording.path}: segment {index} closes on /demo/segment but has no "
                                 "/demo/attention message; expected one at its opening")
        a, c = attention[index], closed[index]
        steps = sorted(rows.get(index, []), key=lambda r: r["t"])
        states = {v: np.array([r[v] for r in steps], float) for v in a["attention"]} if steps else {}
        controllers = c.get("controllers", a.get("controllers", []))  # a_i, known when the segment closes
        out.append(SkillSegment(demo, index, a.get("name", ""), a["action_class"], tuple(controllers),
                                tuple(a["attention"]), dict(a.get("objects", {})), states, start=float(c["start"]),
                                end=float(c["end"]), source=str(recording.path)))
    if any(seg.action_class == "image_feature_guided" for seg in out):
        cams = projections(recording, 0.0)  # the microscopes stand still during a demonstration
        for seg in out:
            seg.cameras = cams
    return out


def run_segments(run_dir) -> list[list[SkillSegment]]:
    """Per demonstration of a run directory (run.json order), its skill segments."""
    run_dir = Path(run_dir)
    out = [segments(path) for path in RunDir(run_dir).demo_files()]
    if not any(out):
        raise RecordingError(f"{run_dir}: no demo has /demo/segment messages; expected a run of a seed 001 "
                             "experiment (demo=precision)")
    return out


def by_stage(demos: list[list[SkillSegment]]) -> list[list[SkillSegment]]:
    """Stage i -> the i-th segment of every demonstration that has it. Algorithm 1 assumes a fixed
    task flow: the i-th segments must agree on action class and controllers."""
    stages: list[list[SkillSegment]] = []
    for segs in demos:
        for seg in segs:
            if seg.index == len(stages):
                stages.append([])
            stage = stages[seg.index]
            if stage and (seg.action_class, seg.controllers) != (stage[0].action_class, stage[0].controllers):
                raise RecordingError(f"{seg.source}: segment {seg.index} is {seg.action_class} with "
                                     f"{list(seg.controllers)}, but demo {stage[0].demo}'s is {stage[0].action_class} "
                                     f"with {list(stage[0].controllers)}; expected the same task flow in every demo")
            stage.append(seg)
    return stages
