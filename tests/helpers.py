"""Test data and small helpers that several test modules share (fixtures and the `workbench` command
runner are in tests/conftest.py): seeded skill demonstrations, synthetic AMP segments, a run's demos,
PNG checks, and the teleop key-script runner."""

from __future__ import annotations

import hashlib
from pathlib import Path

import cv2
import numpy as np

from tests.conftest import make_config
from workbench.experiments.amp_hmm.paper import GENERATED
from workbench.experiments.amp_hmm.segment import Segment
from workbench.record.reader import Recording

# --- skill sequences (the learners, BLEU) -------------------------------------------------------

GRASP = [12, 5, 2, 2, 3, 1, 5, 1, 1, 1, 5]  # the paper's generated grasp sequence


def grasp_demos(seed=0, n=13):
    """``n`` seeded demonstrations of GRASP: independent single-axis moves in either order, and
    sometimes an extra avoidance point."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        s = list(GRASP)
        if rng.random() < 0.5:  # independent single-axis moves in either order
            s[2], s[4] = s[4], s[2]
        if rng.random() < 0.3:  # an extra avoidance point
            s.insert(5, 1)
        out.append(s)
    return out


# --- seed 000: synthetic AMP segments, as a run would hold them ---------------------------------

# which skills each part's assembly has (as the paper's parts 1-3, 4 and 11-13)
PART_SKILLS = {"p1": ("grasp", "handover", "alignment", "insert1"), "p2": ("grasp", "handover", "insert2"),
               "p3": ("grasp", "alignment", "insert1")}


def _variant(base, rng) -> tuple[int, ...]:
    """The paper's sequence with seeded demonstrator variation: a swap, a repeat, or as is."""
    s = list(base)
    r = rng.random()
    if r < 0.35:
        i = int(rng.integers(1, len(s) - 1))
        s[i], s[i + 1] = s[i + 1], s[i]
    elif r < 0.6:
        i = int(rng.integers(1, len(s)))
        s.insert(i, s[i - 1])
    return tuple(s)


def amp_segments(seed: int = 0, demos_per_part: int = 2) -> list[Segment]:
    """Segments of ``demos_per_part`` demos of every part of PART_SKILLS, as a run would hold them."""
    rng = np.random.default_rng(seed)
    out, demo = [], 0
    for part, skills in PART_SKILLS.items():
        for _ in range(demos_per_part):
            t = 0.0
            for skill in skills:
                motions = _variant(GENERATED["hmm"][skill], rng)
                out.append(Segment(demo, part, skill, motions, t, t + len(motions), f"demo_{demo:03d}.mcap", "ok"))
                t += len(motions)
            demo += 1
    return out


# --- recorded runs ------------------------------------------------------------------------------

def run_demos(run_dir) -> list[Path]:
    """A run directory's demo_NNN.mcap files, in order."""
    return sorted(run_dir.glob("demo_*.mcap"))


def payload_hashes(path, run_dir=None) -> dict[str, tuple[int, str]]:
    """topic -> (messages, SHA-256 of every message's log time, sequence and data) of an MCAP file:
    what two recordings of the same demonstration must share (the manifest's creation time and
    config may differ). ``run_dir``: its path in a message (an AMP script's) reads ``<run>``."""
    out, root = {}, str(run_dir).encode() if run_dir is not None else None
    with Recording.open(path) as rec:
        for topic in sorted(rec.topics):
            h, n = hashlib.sha256(), 0
            for _, _, msg in rec._reader.iter_messages(topics=[topic]):
                data = msg.data.replace(root, b"<run>") if root else msg.data
                h.update(msg.log_time.to_bytes(8, "little") + msg.sequence.to_bytes(4, "little") + data)
                n += 1
            out[topic] = (n, h.hexdigest())
    return out


def config_lines_differing(a, b) -> list[str]:
    """The lines of recording ``a``'s config attachment that recording ``b``'s lacks, and back."""
    with Recording.open(a) as ra, Recording.open(b) as rb:
        la, lb = (r.attachment("config.yaml").decode().splitlines() for r in (ra, rb))
    return sorted(set(la) ^ set(lb))


# --- report figures -----------------------------------------------------------------------------

TARGET = (255, 0, 255)  # matplotlib's magenta: the target ξ* marker


def png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def rgb(data: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1].astype(int)


# --- teleoperation ------------------------------------------------------------------------------

def teleop_config(tmp_path, *overrides):
    return make_config("cell=precision", "teleop.live=off", f"recordings_dir={tmp_path}", *overrides, name="teleop")


def final_state(path) -> dict:
    with Recording.open(path) as rec:
        joints = list(rec.messages("/joint_states"))[-1].payload
        io = list(rec.messages("/io"))[-1].payload
        states = [m.payload for m in rec.messages("/demo/state")]
    return {"joints": joints, "io": io, "states": states}


def run_keys(tmp_path, keys: str, *overrides, cell: str = "precision"):
    """Feed a key script to `workbench teleop` in this process; the run directory."""
    from workbench.apps.teleop import replay  # the app layer: only for the tests that drive it

    script = tmp_path / "keys.txt"
    script.write_text(keys)
    cfg = make_config(f"cell={cell}", "teleop.live=off", f"teleop.replay={script}", *overrides, name="teleop")
    replay(cfg, tmp_path / "run")
    return tmp_path / "run"


def log_lines(path) -> list[str]:
    with Recording.open(path) as rec:
        return [m.payload["message"] for m in rec.messages("/log")]
