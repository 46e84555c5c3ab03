"""`workbench teleop` end to end: the teach pendant's and the console's demonstrations learned by
`workbench learn`, the console in a real pty stopped mid-demonstration, and the live Rerun stream."""

from __future__ import annotations

import contextlib
import json
import os
import pty
import select
import signal
import socket
import re
import subprocess
import termios
import threading
import urllib.request

import pytest
import rerun as rr

from tests.conftest import VENV_BIN
from tests.helpers import run_keys, teleop_config
from tests.record.foxglove_checks import foxglove_problems
from tests.waiting import wait_until
from workbench.apps.teleop import teleop_kit
from workbench.experiments.amp_hmm import parse_file
from workbench.experiments.amp_hmm.segment import segments as amp_segments
from workbench.record.reader import Recording
from workbench.teleop.live import LiveView
from workbench.teleop.session import TeleopSession

pytestmark = pytest.mark.slow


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
    given = [{k: v for k, v in i.args.items() if v is not None} for i in script]  # records leave out None
    assert [(i.name, a, i.skill) for i, a in zip(script, given)] == [(r["name"], r["args"], r["skill"]) for r in records]
    assert foxglove_problems(mcap) == []  # the pendant's demo_end fields and /teleop/input in their schemas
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


ESCAPES = re.compile(rb"\x1b(\[[0-?]*[ -/]*[@-~]|[@-Z\\-_])")  # ANSI CSI sequences and 2-byte escapes


class Terminal:
    """The master side of a pty, drained all the time (a full pty would block the console); it
    keeps the last TAIL bytes the console wrote and tells waiters each time more came. ``close``
    stops the drain before it closes the descriptor: a drain still reading that number once it is
    closed reads whatever file gets it next (it took the bytes of the .rrd the test then opened,
    which then read as "not an RRD file" or as missing entities: seen under load, issue 18)."""

    TAIL = 1 << 16

    def __init__(self, fd: int):
        self.fd, self.tail = fd, b""
        self.more, self.stop = threading.Condition(), threading.Event()
        self.drain = threading.Thread(target=self._drain, daemon=True)
        self.drain.start()

    def close(self) -> None:
        self.stop.set()
        self.drain.join()
        os.close(self.fd)

    def _drain(self) -> None:
        while not self.stop.is_set():
            try:
                if select.select([self.fd], [], [], 0.2)[0]:
                    data = os.read(self.fd, 65536)
                    with self.more:
                        self.tail = (self.tail + data)[-self.TAIL:]
                        self.more.notify_all()
            except OSError:  # the console closed the terminal
                return

    def shows(self, needle: bytes) -> bool:
        """The console wrote ``needle`` (its styles and cursor moves aside)."""
        return needle in self.tail or needle in ESCAPES.sub(b"", self.tail)

    def wait_for(self, needle: bytes, seconds: float) -> None:
        with self.more:
            shown = self.more.wait_for(lambda: self.shows(needle), timeout=seconds)
        assert shown, f"the console never showed {needle!r}; it showed: {self.tail[-800:]!r}"

    def raw(self) -> bool:
        """The console's terminal is in raw mode (no line editing): what it is sent now is read
        key by key (the master reports the terminal's modes)."""
        return not termios.tcgetattr(self.fd)[3] & termios.ICANON


def _exit_code(pid: int, seconds: float = 60) -> int:
    """The child's exit code; killed if it has not exited within ``seconds``."""
    status: list[int] = []

    def exited() -> bool:
        done, code = os.waitpid(pid, os.WNOHANG)
        if done:
            status.append(code)
        return bool(done)

    try:
        wait_until(exited, seconds, "the console's exit")
    except AssertionError:
        os.kill(pid, signal.SIGKILL)
        status.append(os.waitpid(pid, 0)[1])
    return os.waitstatus_to_exitcode(status[0])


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
        wait_until(terminal.raw, 60, "the console's terminal in raw mode")
        os.write(fd, b"n")
        wait_until((run_dir / "demo_000.mcap").exists, 120, "the demonstration's file")
        terminal.wait_for(b"recording demonstration 0", 60)
        os.write(fd, b"56\x1b[B\x1b[B\x1b[D")  # m, f; down, down (axis z); left (the jog)
        terminal.wait_for(b"operations 1", 120)  # the jog ran and its state was recorded
        if stop == "ctrl+c":
            os.write(fd, b"\x03")
        else:
            os.kill(pid, 15)
        terminal.wait_for(b"demonstrations in", 120)
    finally:
        code = _exit_code(pid)
        terminal.close()
    assert code == 0
    run = json.loads((run_dir / "run.json").read_text())
    assert [d["outcome"] for d in run["demos"]] == ["interrupted"] and run["interrupted"]
    mcap = run_dir / "demo_000.mcap"
    with Recording.open(mcap) as rec:
        keys = [(m.payload["key"], m.payload["command"]) for m in rec.messages("/teleop/input")]
        # the quit as the operator gave it: ctrl+c is q; SIGTERM ends the input (no key)
        assert [k for k, _ in keys] == ["n", "5", "6", "down", "down", "left", "q" if stop == "ctrl+c" else ""]
        assert keys[-1][1] == "quit"
        assert rec.event_list()[-1] == {**rec.event_list()[-1], "event": "demo_end", "outcome": "interrupted"}
        assert len(list(rec.messages("/demo/state"))) == 2  # t = 0 and after the jog
    check = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(mcap)], capture_output=True, text=True)
    assert check.returncode == 0, check.stdout
    schema = rr.chunk.RrdReader(mcap.with_suffix(".rrd")).stream().collect().schema()
    assert "/teleop/input" in schema.entity_paths() and "step" in [c.name for c in schema.index_columns()]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


DEMO_0 = "teleop_precision-seed0-demo0"


def _last_step(rrd) -> int | None:
    """The last step demonstration 0's recording in an .rrd holds so far (None while it cannot be
    read yet)."""
    try:
        reader = rr.chunk.RrdReader(rrd)
        demo = next(r for r in reader.recordings() if r.recording_id == DEMO_0)
        return int(reader.stream(store=demo).collect().reader(index="step").to_pandas()["step"].max())
    except Exception:  # noqa: BLE001 - a file still being written
        return None


@pytest.mark.filterwarnings("ignore:RRD file has no footer")  # what the CLI's --save writes
def test_live_view_serves_the_web_viewer_and_streams_each_demonstration(tmp_path):
    cfg = teleop_config(tmp_path, "teleop.live=serve", f"teleop.grpc_port={_free_port()}",
                        f"teleop.web_port={_free_port()}")
    view = LiveView(cfg.teleop)
    assert view.page.startswith(f"http://localhost:{cfg.teleop.web_port}/?url=rerun%2Bhttp")
    with urllib.request.urlopen(view.page.replace("localhost", "127.0.0.1"), timeout=10) as page:
        assert page.status == 200 and b"<html" in page.read().lower()
    saved = tmp_path / "live.rrd"  # a viewer that saves what it is sent: the Rerun CLI's --save
    # `rerun` is a Python wrapper around the viewer binary, which gets no signal sent to the wrapper
    # alone: the viewer runs in a process group of its own and the signals go to the group
    viewer = subprocess.Popen([str(VENV_BIN / "rerun"), "--port", str(_free_port()), "--save", str(saved), view.url],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    try:
        with TeleopSession(cfg, tmp_path / "run", teleop_kit(cfg), live=view.url) as session:
            for key in ["n", "5", "6", "down", "down", "left", "enter", "q"]:
                session.put(key)
            session.run()
        last = _last_step(tmp_path / "run" / "demo_000.rrd")
        wait_until(lambda: _last_step(saved) == last, 60, f"the viewer's saved stream up to step {last}", poll=0.5)
        view.close()  # the stream ends first: a viewer still connected to it may not stop on SIGINT
        os.killpg(viewer.pid, signal.SIGINT)  # the viewer saves its file and exits
        try:
            _, err = viewer.communicate(timeout=30)
        except subprocess.TimeoutExpired:  # seen in full runs of the suite only: the file is written
            os.killpg(viewer.pid, signal.SIGKILL)  # as it streams (and was still for 2 s), so read it
            _, err = viewer.communicate()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(viewer.pid, signal.SIGKILL)
        view.close()
    assert saved.is_file(), err.decode()[-1500:]
    reader = rr.chunk.RrdReader(saved)
    demo = next(r for r in reader.recordings() if r.recording_id == DEMO_0)
    live = reader.stream(store=demo).collect().reader(index="step").to_pandas()
    recorded = rr.chunk.RrdReader(tmp_path / "run" / "demo_000.rrd").stream().collect().reader(index="step").to_pandas()
    for column in ("/teleop/input:TextLog:text", "/demo/state/m:Scalars:scalars", "/wrench/m3/force:Scalars:scalars"):
        assert column in live.columns, column
    assert live["step"].max() == recorded["step"].max()  # the whole demonstration went live
