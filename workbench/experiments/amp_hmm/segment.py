"""Cut recorded AMP demonstrations into per-skill segments (what the learners train on).

A demonstration's ``/amp/instruction`` messages, in script order (their ``index``: several
instructions can end at the same sim time), split into consecutive runs of equal (part, skill);
runs without a skill are left out.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from pathlib import Path

from workbench.errors import RecordingError
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.record.reader import Recording
from workbench.record.rundir import RunDir

TOPIC = "/amp/instruction"


@dataclass(frozen=True)
class Segment:
    demo: int  # demo index (from /events demo_start, else from the file name demo_NNN)
    part: str
    skill: str
    motions: tuple[int, ...]  # Table 1 motion numbers, in script order
    start: float  # sim time s: the first instruction's start
    end: float  # the last instruction's end
    source: str  # path of the .mcap
    outcome: str  # "ok" if every instruction was ok, else the first non-ok outcome


def segments(recording) -> list[Segment]:
    """The skill segments of one recording (a ``Recording`` or a path to its .mcap), in script
    order; [] if it has no /amp/instruction messages."""
    if not isinstance(recording, Recording):
        with Recording.open(recording) as rec:
            return segments(rec)
    if TOPIC not in recording.topics:
        return []
    demo = RunDir.demo_index(recording)
    messages = sorted(recording.messages(TOPIC), key=lambda m: (m.payload["index"], m.time))
    out = []
    for (part, skill), group in itertools.groupby((m.payload for m in messages),
                                                  key=lambda p: (p.get("part", ""), p.get("skill", ""))):
        if not skill:
            continue
        group = list(group)
        outcome = next((p["outcome"] for p in group if p["outcome"] != "ok"), "ok")
        out.append(Segment(demo, part, skill, tuple(int(p["motion"]) for p in group), float(group[0]["start"]),
                           float(group[-1]["end"]), str(recording.path), outcome))
    return out


def run_segments(run_dir) -> list[Segment]:
    """Every segment of every demo of a run directory, demos in run.json order."""
    run_dir = Path(run_dir)
    out = [s for path in RunDir(run_dir).demo_files() for s in segments(path)]
    if not out:
        raise RecordingError(f"{run_dir}: no demo has {TOPIC} messages with a skill; expected an AMP run "
                             f"(scripts labelled with @skill)")
    return out


def by_skill(segs) -> dict[str, list[Segment]]:
    """skill -> its segments (in the given order); skills in SKILLS order, unknown ones after."""
    out: dict[str, list[Segment]] = {}
    for s in sorted(segs, key=lambda s: SKILLS.index(s.skill) if s.skill in SKILLS else len(SKILLS)):
        out.setdefault(s.skill, []).append(s)
    return out
