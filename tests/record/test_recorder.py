"""A recorded run (2 demos of the default experiment, in this process): both files of every demo, the
topics' counts and rates, images, /tf, the manifest, read back with our reader, rerun's reader and
rerun's checker."""

import json
import subprocess

import numpy as np
import pytest
import rerun as rr
import yaml

from tests.conftest import VENV_BIN
from tests.helpers import run_demos as _demos
from workbench.errors import RecordingError
from workbench.record.reader import Recording
from workbench.record.topics import spec_for


def test_every_demo_has_both_files_and_inserts(recorded_run):
    run = json.loads((recorded_run / "run.json").read_text())
    assert len(run["demos"]) == 2 and len(_demos(recorded_run)) == 2
    for d in run["demos"]:
        assert d["outcome"] == "success"
        assert (recorded_run / f"demo_{d['demo']:03d}.rrd").stat().st_size > 0


def test_topics_counts_and_rates(recorded_run):
    with Recording.open(_demos(recorded_run)[0]) as rec:
        topics = rec.topics
        for name in ("/scene", "/tf", "/joint_states", "/io", "/wrench/wrist", "/wrench/wrist/filtered",
                     "/camera/overview/image", "/camera/overview/calibration", "/camera/closeup/image",
                     "/events", "/log"):
            assert topics[name].count > 0, name
            assert topics[name].schema == spec_for(name).kind.schema_name
        assert topics["/tf"].rate == pytest.approx(100.0, rel=0.01)
        assert topics["/wrench/wrist"].rate == pytest.approx(500.0, rel=0.01)
        assert topics["/camera/overview/image"].rate == pytest.approx(10.0, rel=0.02)
        assert topics["/scene"].count == 1
        assert topics["/tf"].count == topics["/joint_states"].count == topics["/io"].count


def test_images_decode_to_the_configured_size(recorded_run):
    with Recording.open(_demos(recorded_run)[0]) as rec:
        frames = list(rec.images("overview"))
        assert len(frames) == rec.topics["/camera/overview/image"].count
        t, img = frames[0]
        assert img.shape == (240, 320, 3) and img.dtype == np.uint8 and img.std() > 5
        _, top = next(rec.images("closeup"))
        assert top.shape == (240, 240, 3)
        with pytest.raises(RecordingError, match="no camera 'side'"):
            next(rec.images("side"))


def test_tf_agrees_with_joint_states_and_the_outcome(recorded_run):
    run = json.loads((recorded_run / "run.json").read_text())
    with Recording.open(_demos(recorded_run)[0]) as rec:
        tf, js = rec.table("/tf"), rec.table("/joint_states")
        # a Cartesian gantry: carriage frames move by exactly their axis positions
        np.testing.assert_allclose(tf["gantry/x.x"], js["gantry/x.position"], atol=2e-6)
        np.testing.assert_allclose(tf["gantry/y.y"], js["gantry/y.position"], atol=2e-6)
        np.testing.assert_allclose(tf["gantry/z.z"] - 0.150, js["gantry/z.position"], atol=2e-6)
        cfg = yaml.safe_load(rec.attachment("config.yaml"))
        hole_xy = np.array(cfg["cell"]["parts"]["hole"]["position"]) * 1e-3
        end = tf.iloc[-1]
        lateral = np.hypot(end["peg.x"] - hole_xy[0], end["peg.y"] - hole_xy[1])
        assert lateral == pytest.approx(run["demos"][0]["lateral_error_m"], abs=1e-6)
        assert lateral < 0.05e-3 + 2e-6  # within the radial clearance


def test_manifest_and_config_attachment(recorded_run):
    with Recording.open(_demos(recorded_run)[1]) as rec:
        m = rec.manifest
        assert m["seed"] == "0" and m["demo"] == "1" and m["experiment"] == "pick_insert"
        assert m["packages"]["pybullet"] and m["git_revision"]
        assert yaml.safe_load(m["config"]) == yaml.safe_load(rec.attachment("config.yaml"))


def test_files_pass_rerun_mcap_check(recorded_run):
    for path in _demos(recorded_run):
        out = subprocess.run([str(VENV_BIN / "rerun"), "mcap", "check", str(path)], capture_output=True, text=True)
        assert out.returncode == 0, out.stdout + out.stderr


def test_rrd_reads_back_with_rerun_and_matches_mcap(recorded_run):
    path = _demos(recorded_run)[0]
    df = rr.chunk.RrdReader(path.with_suffix(".rrd")).stream().collect().reader(index="step").to_pandas()
    for col in ("/wrench/wrist/force:Scalars:scalars", "/peg:Transform3D:translation",
                "/camera/overview/image:EncodedImage:blob", "/events:TextLog:text", "sim_time"):
        assert col in df.columns, col
    with Recording.open(path) as rec:
        wrench = rec.table("/wrench/wrist")
        tf = rec.table("/tf")
    forces = df[["step", "/wrench/wrist/force:Scalars:scalars"]].dropna()
    last = forces.iloc[-1]
    np.testing.assert_allclose(np.asarray(last.iloc[1]), wrench.iloc[-1][["fx", "fy", "fz"]].to_numpy(), atol=1e-6)
    assert int(last["step"]) == int(wrench.iloc[-1]["step"])
    pegs = df["/peg:Transform3D:translation"].dropna()
    vec = lambda cell: np.stack(list(cell)).astype(float).ravel()  # noqa: E731 - one translation cell
    np.testing.assert_allclose(vec(pegs.iloc[-1]), tf.iloc[-1][["peg.x", "peg.y", "peg.z"]].to_numpy(dtype=float),
                               atol=1e-6)  # float32 in Rerun
    # the 3D scene moves: the peg's pose changes along the recording
    assert np.linalg.norm(vec(pegs.iloc[-1]) - vec(pegs.iloc[0])) > 0.05
