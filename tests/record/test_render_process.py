"""The cameras with a rate rendered in a render process (record.render=process, README "Rendering
beside the simulation"): the same recording, message for message, as rendered in the simulation's
process; a render process that dies is a clean error and leaves files that open."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
from mcap.reader import make_reader

from workbench.errors import RecordingError
from workbench.experiment import record
from workbench.record.reader import Recording
from workbench.record.recorder import Sampler

# a short real demo (its approach phase runs out after 0.5 s); the overview camera with sensor noise,
# drawn from its own stream in whichever process renders it
SHORT = ("experiment=pick_insert", "demo.phase_timeout=0.5", "jobs=1", "record.rerun=false",
         "cell.cameras.overview.noise_std=3.0")


def _messages(path) -> list[tuple[str, int, bytes]]:
    with open(path, "rb") as f:
        return [(ch.topic, msg.log_time, bytes(msg.data)) for _, ch, msg in make_reader(f).iter_messages()]


@pytest.fixture(scope="module")
def inline_run(tmp_path_factory):
    from tests.conftest import make_config

    out = tmp_path_factory.mktemp("inline") / "run"
    record(make_config(*SHORT, "demos=1", "record.render=inline"), out)
    return out


def test_a_render_process_records_the_same_messages_as_inline(config, inline_run, tmp_path):
    record(config(*SHORT, "demos=1", "record.render=process"), tmp_path / "run")
    inline, process = (_messages(d / "demo_000.mcap") for d in (inline_run, tmp_path / "run"))
    images = [m for m in process if m[0].endswith("/image")]
    assert len(images) >= 10 and {m[0] for m in images} == {"/camera/overview/image", "/camera/closeup/image"}
    assert [m[:2] for m in process] == [m[:2] for m in inline]  # the same topics at the same times, in order
    assert process == inline  # every byte of every message: the images are the in-process render's
    with Recording(inline_run / "demo_000.mcap") as rec:
        first, last = (frame[1] for frame in list(rec.images("overview"))[::len(images) // 2 - 1][:2])
    assert not np.array_equal(first, last)  # the frames compared show the cell moving


def test_a_render_process_that_dies_raises_and_leaves_files_that_open(config, tmp_path, monkeypatch):
    sample, frames = Sampler.sample, []

    def kill_at_the_third_frame(self):
        sample(self)
        if self.writer.renderer is not None and self.cell.step_count % 50 == 0:
            frames.append(self.cell.step_count)
            if len(frames) == 3:
                os.kill(self.writer.renderer.proc.pid, signal.SIGKILL)
                self.writer.renderer.proc.join()

    monkeypatch.setattr(Sampler, "sample", kill_at_the_third_frame)
    with pytest.raises(RecordingError, match=r"the render process \(pid \d+\) died \(killed by SIGKILL\) in "):
        record(config(*SHORT, "demos=1", "record.render=process"), tmp_path / "run")
    with Recording(tmp_path / "run" / "demo_000.mcap") as rec:
        assert rec.topics["/joint_states"].count > frames[-1] / 10  # every state up to the error (100 Hz)
        # the images rendered before it died (it may not have rendered any: it starts in ~1 s)
        assert rec.topics.get("/camera/overview/image") is None or rec.topics["/camera/overview/image"].count <= 3
        assert rec.event_list()[-1]["event"] == "demo_end" and rec.event_list()[-1]["outcome"] == "error"


def test_record_render_must_be_process_or_inline(config, tmp_path):
    from workbench.errors import ConfigError

    with pytest.raises(ConfigError, match=r"record.render: got 'gpu', expected process or inline"):
        record(config(*SHORT, "demos=1", "record.render=gpu"), tmp_path / "run")


def test_a_precision_capture_renders_the_views_the_vision_reads_and_the_monitors_stream(config, tmp_path):
    """A pose alignment: side and mid captured at each step of Algorithm 1, up and overview on
    their 2 Hz clock (frames at every 500th step, step 0 included), in the render process."""
    run = record(config("experiment=precision_align", "demos=1", "precision.full_demos=0", "jobs=1",
                        "record.rerun=false"), tmp_path / "run")
    steps = run["demos"][0]["steps"]
    with Recording(tmp_path / "run" / "demo_000.mcap") as rec:
        count = {v: rec.topics[f"/camera/{v}/image"].count for v in ("side", "mid", "up", "overview")}
        up_times = [t for t, _ in rec.frames("up")]
    assert count["side"] == count["mid"] > 5
    assert count["up"] == count["overview"] == steps // 500 + 1
    assert np.allclose(np.diff(up_times), 0.5)
