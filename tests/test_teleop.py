"""`workbench teleop`: the console driven headlessly (Textual's pilot, and a real pty), key scripts,
replays, guard rails and the live Rerun stream; every check reads the real recordings back."""

from __future__ import annotations

import asyncio
import json
import os
import pty
import re
import select
import signal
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
from workbench.errors import ConfigError
from workbench.learn.segments import segments as skill_segments
from workbench.record.reader import Recording
from workbench.teleop.console import REFRESH_S, TeleopConsole
from workbench.teleop.keys import KeyScriptError, parse_keys
from workbench.teleop.live import LiveView
from workbench.teleop.session import TeleopSession

from .conftest import VENV_BIN, make_config

# a short seed 001 demonstration: image feature attention, one jog of m1 in x; force attention, one
# jog down; grip attention, the gripper opens; then a jog with no attention (refused), finish, quit
DEMO_KEYS = ["n", "1", "2", "3", "4", "right", "0", "5", "6", "down", "down", "left", "0", "7", "g", "0", "right",
             "enter", "q"]
HELP_AT = 8  # the help screen is opened and closed after this key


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
                if i == HELP_AT:
                    await pilot.press("question_mark")
                    await pilot.pause(REFRESH_S * 3)  # the panels refresh behind it
                    shown["help"] = str(app.screen.query_one("#help").render())
                    await pilot.press("escape")
                    await pilot.pause()
                    shown["after help"] = type(app.screen).__name__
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
    assert "→  jog the axis one step in +" in shown["help"] and "ImageProcessing" not in shown["help"]
    assert "1  selective attention on Ip1" in shown["help"] and shown["after help"] == "Screen"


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


def run_keys(tmp_path, keys: str, *overrides, cell: str = "precision"):
    """Feed a key script to `workbench teleop` in this process; the run directory."""
    script = tmp_path / "keys.txt"
    script.write_text(keys)
    cfg = make_config(f"cell={cell}", "teleop.live=off", f"teleop.replay={script}", *overrides, name="teleop")
    replay(cfg, tmp_path / "run")
    return tmp_path / "run"


def log_lines(path) -> list[str]:
    with Recording.open(path) as rec:
        return [m.payload["message"] for m in rec.messages("/log")]


def test_guard_rails_stop_a_jog_at_the_force_limit_and_refuse_one_past_an_axis_limit(tmp_path):
    keys = """n
5
6
down 2    # m1 z
]         # 1 mm (step 3)
left 4    # down into the cavity, 1 mm a key
tab 2     # m3, its first axis
down      # rx: step 3 is 6 deg, past its 5 deg limit
right
enter
q
"""
    run = run_keys(tmp_path, keys, "teleop.steps_deg=[0.001,0.01,0.1,6.0]")
    mcap = run / "demo_000.mcap"
    lines = log_lines(mcap)
    stops = [line for line in lines if line.startswith("force limit:")]
    assert stops and all("> teleop.force_limit 1 N; the jog stopped" in line for line in stops)
    assert any(re.fullmatch(r"m3\.rx: 5\.\d{4} deg is past its limits \[-5, 5\]; the jog is refused", line)
               for line in lines)  # m3 starts tilted (the task's start pose)
    force = skill_segments(mcap)[0]
    assert force.controllers == ("m1",) and force.steps == 5  # t = 0 and the four jogs; not the refused one
    z = force.states["m"][:, 2] * 1e3  # mm
    assert z[-1] - z[0] > -4.0 + 0.5  # stopped well short of the 4 mm commanded
    assert np.abs(force.states["f"]).max() < 1.5  # not driven through the part
    with Recording.open(mcap) as rec:
        refused = [m.time for m in rec.messages("/teleop/input") if m.payload["key"] == "right"][0]
        rx = [(m.time, dict((n, p) for n, p, _, _ in m.payload)["m3/rx"]) for m in rec.messages("/joint_states")]
        targets = [m.payload for m in rec.messages("/teleop/input")]
    before = [v for t, v in rx if t <= refused][-1]
    assert abs(np.degrees(rx[-1][1] - before)) < 0.002  # the refused jog did not move m3
    assert targets[-1]["command"] == "finish"


def test_pendant_records_amp_instructions_that_the_learners_and_run_script_take(tmp_path):
    keys = """n
right         # a jog, then discarded
delete
n
k             # @skill grasp
right 2       # the robot's TCP x + 1 mm, twice: RobotMove to taught points
down 2        # z
left          # RobotMove z - 1 mm
k             # @skill handover
tab           # the MAM
right         # AxisMove 1
i 4           # light upper
o             # LightSource upper on
p             # ImageProcessing tray_pose
enter
q
"""
    run = run_keys(tmp_path, keys, cell="modular")
    summary = json.loads((run / "run.json").read_text())
    assert [(d["demo"], d["outcome"]) for d in summary["demos"]] == [(0, "success")]
    with Recording.open(run / "discarded" / "demo_000_0.mcap") as rec:  # kept, out of the way
        assert [m.payload["name"] for m in rec.messages("/amp/instruction")] == ["RobotMove"]
    mcap = run / "demo_000.mcap"
    with Recording.open(mcap) as rec:
        records = [m.payload for m in rec.messages("/amp/instruction")]
    assert [(r["motion"], r["skill"], r["outcome"]) for r in records] == [
        (1, "grasp", "ok"), (1, "grasp", "ok"), (1, "grasp", "ok"), (2, "handover", "ok"), (8, "handover", "ok"),
        (9, "handover", "ok")]
    assert records[3]["args"] == {"axis": 1, "position": 1.0, "speed": 50.0}
    assert [(s.skill, s.motions) for s in amp_segments(mcap)] == [("grasp", (1, 1, 1)), ("handover", (2, 8, 9))]
    script = parse_file(run / "scripts" / "demo_000.amp")  # the teach pendant's program
    assert [(i.name, i.args, i.skill) for i in script] == [(r["name"], r["args"], r["skill"]) for r in records]
    assert list(script.points) == ["p1", "p2", "p3"]
    learned = subprocess.run([str(VENV_BIN / "workbench"), "learn", f"run={run}"], capture_output=True, text=True)
    assert learned.returncode == 0, learned.stderr[-2000:]
    assert (run / "models" / "grasp" / "hmm.json").is_file() and (run / "models" / "handover" / "hmm.json").is_file()


def test_two_console_demonstrations_learn_a_skill(tmp_path):
    demo = "1\n2\n3\n4\nright 3\n0\n5\n6\ndown 2\nleft 3\nenter\n"  # align in x, then down in z
    run = run_keys(tmp_path, "n\n" + demo + "n\ndown\n" + demo + "q\n")  # the second starts on z: back to x
    learned = subprocess.run([str(VENV_BIN / "workbench"), "learn", f"run={run}"], capture_output=True, text=True)
    assert learned.returncode == 0, learned.stderr[-2000:]
    summary = json.loads((run / "models" / "skill" / "summary.json").read_text())
    assert [(a["name"], a["action_class"], a["controllers"], len(a["demos"])) for a in summary["actions"]] == [
        ("pose alignment", "image_feature_guided", ["m1"], 2), ("compliant insertion", "force_constrained", ["m1"], 2)]


class Terminal:
    """The master side of a pty, drained all the time (a full pty would block the console); it
    keeps the last TAIL bytes the console wrote."""

    TAIL = 1 << 16

    def __init__(self, fd: int):
        self.fd, self.tail = fd, b""
        threading.Thread(target=self._drain, daemon=True).start()

    def _drain(self) -> None:
        while True:
            try:
                if select.select([self.fd], [], [], 0.2)[0]:
                    self.tail = (self.tail + os.read(self.fd, 65536))[-self.TAIL:]
            except OSError:  # the console closed the terminal
                return

    def wait_for(self, needle: bytes, seconds: float) -> None:
        deadline = time.time() + seconds
        while needle not in self.tail:
            assert time.time() < deadline, f"the console never showed {needle!r}; it showed: {self.tail[-800:]!r}"
            time.sleep(0.2)


def _exit_code(pid: int, seconds: float = 60) -> int:
    """The child's exit code; killed if it has not exited within ``seconds``."""
    deadline = time.time() + seconds
    while time.time() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.2)
    os.kill(pid, signal.SIGKILL)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


@pytest.mark.parametrize("stop", ["ctrl+c", "SIGTERM"])
def test_console_in_a_real_terminal_keeps_the_demonstration_when_stopped(tmp_path, stop):
    """`workbench teleop` in a pty: keys typed as a terminal sends them; Ctrl-C, or SIGTERM, mid-demo."""
    run_dir = tmp_path / "run"
    pid, fd = pty.fork()
    if pid == 0:  # the child: the console, on this terminal
        os.environ.update(TERM="xterm-256color", COLUMNS="160", LINES="50")
        os.execv(str(VENV_BIN / "workbench"), ["workbench", "teleop", "teleop.live=off", f"hydra.run.dir={run_dir}"])
    terminal = Terminal(fd)
    try:
        terminal.wait_for(b"press n", 120)
        time.sleep(1.0)  # the console's input thread reads the terminal in raw mode by now
        os.write(fd, b"n")
        deadline = time.time() + 120
        while not (run_dir / "demo_000.mcap").exists():
            assert time.time() < deadline, "the demonstration did not start"
            time.sleep(0.2)
        for key in (b"5", b"6", b"\x1b[B", b"\x1b[B", b"\x1b[D"):  # m, f; down, down (axis z); left (jog)
            os.write(fd, key)
            time.sleep(0.3)
        time.sleep(2.0)
        if stop == "ctrl+c":
            os.write(fd, b"\x03")
        else:
            os.kill(pid, 15)
        terminal.wait_for(b"demonstrations in", 120)
    finally:
        code = _exit_code(pid)
        os.close(fd)
    assert code == 0
    run = json.loads((run_dir / "run.json").read_text())
    assert [d["outcome"] for d in run["demos"]] == ["interrupted"] and run["interrupted"]
    mcap = run_dir / "demo_000.mcap"
    with Recording.open(mcap) as rec:
        keys = [(m.payload["key"], m.payload["command"]) for m in rec.messages("/teleop/input")]
        # the quit as the operator gave it: ctrl+c is q; SIGTERM ends the input (no key)
        assert [k for k, _ in keys] == ["n", "5", "6", "down", "down", "left", "q" if stop == "ctrl+c" else ""]
        assert keys[-1][1] == "quit"
        assert rec.events()[-1] == {**rec.events()[-1], "event": "demo_end", "outcome": "interrupted"}
        assert len(list(rec.messages("/demo/state"))) == 2  # t = 0 and after the jog
    check = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(mcap)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    assert "/teleop/input" in rr.chunk.RrdReader(mcap.with_suffix(".rrd")).stream().collect().reader(
        index="step").to_pandas().columns.str.split(":").str[0].tolist()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_until_still(path, seconds: float = 60) -> None:
    """Until the file has stopped growing for 2 s."""
    deadline, last, still = time.time() + seconds, -1, 0
    while still < 4 and time.time() < deadline:
        size = path.stat().st_size if path.exists() else -1
        still, last = (still + 1 if size == last and size > 0 else 0), size
        time.sleep(0.5)


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # what the CLI's --save writes
def test_live_view_serves_the_web_viewer_and_streams_each_demonstration(tmp_path):
    cfg = teleop_config(tmp_path, "teleop.live=serve", f"teleop.grpc_port={_free_port()}",
                        f"teleop.web_port={_free_port()}")
    view = LiveView(cfg.teleop)
    assert view.page.startswith(f"http://localhost:{cfg.teleop.web_port}/?url=rerun%2Bhttp")
    with urllib.request.urlopen(view.page.replace("localhost", "127.0.0.1"), timeout=10) as page:
        assert page.status == 200 and b"<html" in page.read().lower()
    saved = tmp_path / "live.rrd"  # a viewer that saves what it is sent: the Rerun CLI's --save
    viewer = subprocess.Popen([str(VENV_BIN / "rerun"), "--port", str(_free_port()), "--save", str(saved), view.url],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        with TeleopSession(cfg, tmp_path / "run", live=view.url) as session:
            for key in ["n", "5", "6", "down", "down", "left", "enter", "q"]:
                session.put(key)
            session.run()
        _wait_until_still(saved)
        viewer.send_signal(signal.SIGINT)  # the viewer saves its file and exits
        _, err = viewer.communicate(timeout=60)
    finally:
        viewer.kill()
        view.close()
    assert saved.is_file(), err.decode()[-1500:]
    reader = rr.chunk.RrdReader(saved)
    demo = next(r for r in reader.recordings() if r.recording_id == "teleop_precision-seed0-demo0")
    live = reader.stream(store=demo).collect().reader(index="step").to_pandas()
    recorded = rr.chunk.RrdReader(tmp_path / "run" / "demo_000.rrd").stream().collect().reader(index="step").to_pandas()
    for column in ("/teleop/input:TextLog:text", "/demo/state/m:Scalars:scalars", "/wrench/m3/force:Scalars:scalars"):
        assert column in live.columns, column
    assert live["step"].max() == recorded["step"].max()  # the whole demonstration went live


def test_live_view_names_a_port_in_use(tmp_path):
    with socket.socket() as taken:
        taken.bind(("0.0.0.0", 0))
        taken.listen()
        port = taken.getsockname()[1]
        cfg = teleop_config(tmp_path, "teleop.live=serve", f"teleop.grpc_port={port}")
        with pytest.raises(ConfigError, match=rf"teleop.grpc_port: port {port} is in use \(a Rerun viewer\?"):
            LiveView(cfg.teleop)
