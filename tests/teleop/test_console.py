"""The teleop console driven headlessly by Textual's pilot: what it shows, the demonstration recorded as
Algorithm 1's segments, and the recorded keys replayed to the same demonstration."""

from __future__ import annotations

import asyncio
import json
import threading

import numpy as np
import pytest

from tests.helpers import final_state, teleop_config
from tests.record.foxglove_checks import foxglove_problems
from workbench.apps.teleop import replay, teleop_kit
from workbench.experiments.precision.segments import segments as skill_segments
from workbench.record.reader import Recording
from workbench.teleop.console import HelpScreen, TeleopConsole
from workbench.teleop.session import TeleopSession

# a short seed 001 demonstration: image feature attention, one jog of m1 in x; force attention, one
# jog down; grip attention, the gripper opens; then a jog with no attention (refused), finish, quit
DEMO_KEYS = ["n", "1", "2", "3", "4", "right", "0", "5", "6", "down", "down", "left", "0", "7", "g", "0", "right",
             "enter", "q"]
HELP_AT = 8  # the help screen is opened and closed after this key


@pytest.fixture(scope="module")
def console_demo(tmp_path_factory):
    """The console, driven by Textual's pilot through DEMO_KEYS; what it showed along the way."""
    tmp = tmp_path_factory.mktemp("teleop")
    cfg = teleop_config(tmp)
    session = TeleopSession(cfg, tmp / "console", teleop_kit(cfg)).__enter__()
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
                if i == HELP_AT:
                    await pilot.press("question_mark")
                    for _ in range(1000):  # pushed once the key is handled
                        if isinstance(app.screen, HelpScreen):
                            break
                        await pilot.pause()
                    app.refresh_status()  # what the timer does: the panels refresh behind the help
                    await pilot.pause()
                    shown["help"] = str(app.screen.query_one("#help").render())
                    await pilot.press("escape")
                    await pilot.pause()
                    shown["after help"] = type(app.screen).__name__
            await asyncio.to_thread(worker.join, 300)  # the session ends on q

    try:
        asyncio.run(drive())
    finally:
        session.__exit__()
    assert not worker.is_alive()
    return {"cfg": cfg, "run": tmp / "console", "shown": shown, "tmp": tmp, "app": app}


def test_console_shows_attention_segments_positions_and_refusals(console_demo):
    shown = console_demo["shown"]
    assert "idle: press n" in shown["0:n"] or "recording demonstration 0" in shown["0:n"]
    assert "class: image_feature_guided" in shown["4:4"] and "no segment open" in shown["4:4"]
    assert "segment 0 pose alignment (image_feature_guided), 2 steps, controllers m1" in shown["5:right"]
    assert "opens a new segment at the next operation" in shown["8:6"]
    assert "segment 1 compliant insertion (force_constrained)" in shown["11:left"]
    assert "set the selective attention first" in shown["16:right"]
    assert "idle: press n to start demonstration 1" in shown["17:enter"]
    assert "→  jog the axis one step in +" in shown["help"] and "ImageProcessing" not in shown["help"]
    assert "1  selective attention on Ip1" in shown["help"] and shown["after help"] == "Screen"


def test_a_refresh_while_the_console_closes_is_a_no_op(console_demo):
    # the refresh timer fires while Textual prunes the panels at shutdown (seen on a loaded machine)
    app = console_demo["app"]
    assert not app.is_running
    app.refresh_status()


def test_console_demonstration_is_recorded_as_algorithm_1_segments(console_demo):
    run = json.loads((console_demo["run"] / "run.json").read_text())
    assert [d["outcome"] for d in run["demos"]] == ["success"]
    mcap = console_demo["run"] / "demo_000.mcap"
    with Recording.open(mcap) as rec:
        keys = [m.payload for m in rec.messages("/teleop/input")]
        attention = [m.payload for m in rec.messages("/demo/attention")]
        bounds = [(m.payload["event"], m.payload["segment"]) for m in rec.messages("/demo/segment")]
        assert {"/tf", "/joint_states", "/io", "/wrench/m3", "/camera/side/image", "/camera/mid/image"} <= set(rec.topics)
    assert foxglove_problems(mcap) == []  # the teleoperated demo_end fields and /teleop/input in their schemas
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
