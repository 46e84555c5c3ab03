"""`workbench teleop`: the console driven headlessly (Textual's pilot, and a real pty), key scripts,
replays, guard rails and the live Rerun stream; every check reads the real recordings back."""

from __future__ import annotations

import asyncio
import json
import os
import pty
import select
import socket
import subprocess
import threading
import time
import urllib.request

import numpy as np
import pytest
import rerun as rr

from workbench.amp import parse_file
from workbench.amp.segment import segments as amp_segments
from workbench.apps.teleop import replay
from workbench.learn.segments import segments as skill_segments
from workbench.record.reader import Recording
from workbench.teleop.console import TeleopConsole
from workbench.teleop.keys import KeyScriptError, parse_keys
from workbench.teleop.live import LiveView
from workbench.teleop.session import TeleopSession

from .conftest import VENV_BIN, make_config

# a short seed 001 demonstration: image feature attention, one jog of m1 in x; force attention, one
# jog down; grip attention, the gripper opens; then a jog with no attention (refused), finish, quit
DEMO_KEYS = ["n", "1", "2", "3", "4", "right", "0", "5", "6", "down", "down", "left", "0", "7", "g", "0", "right",
             "enter", "q"]


def teleop_config(tmp_path, *overrides):
    return make_config("cell=precision", "teleop.live=off", f"out_dir={tmp_path}", *overrides, name="teleop")


def final_state(path) -> dict:
    with Recording.open(path) as rec:
        joints = list(rec.messages("/joint_states"))[-1].payload
        io = list(rec.messages("/io"))[-1].payload
        states = [m.payload for m in rec.messages("/demo/state")]
    return {"joints": joints, "io": io, "states": states}


def test_key_scripts_parse_with_aliases_counts_and_clear_errors(tmp_path):
    assert parse_keys("n\n] 2  # larger\n\n? \nright 3\n", "precision") == \
        ["n", "right_square_bracket", "right_square_bracket", "question_mark", "right", "right", "right"]
    with pytest.raises(KeyScriptError, match=r"keys.txt:2: unknown key 'x' for the precision cell"):
        parse_keys("n\nx\n", "precision", "keys.txt")
    with pytest.raises(KeyScriptError, match=r"keys.txt:1: expected `KEY \[COUNT\]`"):
        parse_keys("right -2\n", "precision", "keys.txt")
    with pytest.raises(KeyScriptError, match="unknown key 'p'"):  # an image program is the modular cell's
        parse_keys("p\n", "precision", "keys.txt")


@pytest.fixture(scope="module")
def console_demo(tmp_path_factory):
    """The console, driven by Textual's pilot through DEMO_KEYS; what it showed along the way."""
    tmp = tmp_path_factory.mktemp("teleop")
    cfg = teleop_config(tmp)
    session = TeleopSession(cfg, tmp / "console").__enter__()
    app = TeleopConsole(session, "live: off")
    shown: dict[str, str] = {}
    worker = threading.Thread(target=session.run)

    def text(widget: str) -> str:
        return str(app.query_one(widget).render())

    async def drive():
        async with app.run_test(size=(160, 50)) as pilot:
            worker.start()
            for i, key in enumerate(DEMO_KEYS):
                await pilot.press(key)
                await asyncio.to_thread(session.inputs.join)  # the session ran the key
                app.refresh_status()
                await pilot.pause()
                shown[f"{i}:{key}"] = "\n".join(text(w) for w in ("#axes", "#attention", "#demo", "#message"))
            await asyncio.to_thread(worker.join, 60)

    try:
        asyncio.run(drive())
    finally:
        session.__exit__()
    assert not worker.is_alive()
    return {"cfg": cfg, "run": tmp / "console", "shown": shown, "tmp": tmp}


def test_console_shows_attention_segments_positions_and_refusals(console_demo):
    shown = console_demo["shown"]
    assert "idle: press n" in shown["0:n"] or "recording demonstration 0" in shown["0:n"]
    assert "class: image_feature_guided" in shown["4:4"] and "no segment open" in shown["4:4"]
    assert "segment 0 pose alignment (image_feature_guided), 2 steps, controllers m1" in shown["5:right"]
    assert "opens a new segment at the next operation" in shown["8:6"]
    assert "segment 1 compliant insertion (force_constrained)" in shown["11:left"]
    assert "set the selective attention first" in shown["16:right"]
    assert "idle: press n to start demonstration 1" in shown["17:enter"]


def test_console_demonstration_is_recorded_as_algorithm_1_segments(console_demo):
    run = json.loads((console_demo["run"] / "run.json").read_text())
    assert [d["outcome"] for d in run["demos"]] == ["success"]
    mcap = console_demo["run"] / "demo_000.mcap"
    with Recording.open(mcap) as rec:
        keys = [m.payload for m in rec.messages("/teleop/input")]
        attention = [m.payload for m in rec.messages("/demo/attention")]
        bounds = [(m.payload["event"], m.payload["segment"]) for m in rec.messages("/demo/segment")]
        assert {"/tf", "/joint_states", "/io", "/wrench/m3", "/camera/side/image", "/camera/mid/image"} <= set(rec.topics)
    # every key of the demonstration, in order (q came after it ended)
    assert [k["key"] for k in keys] == DEMO_KEYS[:-1] and keys[0]["command"] == "start"
    assert keys[0]["selection"]["manipulator"] == "m1"
    # a segment per change of attention that an operation followed (Algorithm 1)
    assert [a["action_class"] for a in attention] == ["image_feature_guided", "force_constrained", "grip"]
    assert bounds == [("open", 0), ("close", 0), ("open", 1), ("close", 1), ("open", 2), ("close", 2)]
    segs = skill_segments(mcap)
    assert [(s.name, s.controllers, s.steps) for s in segs] == [
        ("pose alignment", ("m1",), 2), ("compliant insertion", ("m1",), 2), ("release object 1", ("gripper1",), 2)]
    image, force, grip = segs
    assert image.states["Ip1"].shape == (2, 4) and image.cameras  # the learners' inputs, as from a script
    assert image.states["Ip1"][1, 0] - image.states["Ip1"][0, 0] > 1.0  # object 1 moved right in image 1
    np.testing.assert_allclose(force.states["m"][1] - force.states["m"][0], [0, 0, -1e-4], atol=2e-6)  # 100 µm down
    assert grip.states["grip"].ravel().tolist() == [1.0, 0.0]


def test_replaying_the_recorded_keys_gives_the_same_demonstration(console_demo):
    cfg, mcap = console_demo["cfg"], console_demo["run"] / "demo_000.mcap"
    cfg.teleop.replay = str(mcap)
    out = console_demo["tmp"] / "replayed"
    run = replay(cfg, out)
    assert [d["outcome"] for d in run["demos"]] == ["success"]
    again = final_state(out / "demo_000.mcap")
    first = final_state(mcap)
    assert again == first and len(first["states"]) == 6
