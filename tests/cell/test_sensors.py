"""The force sensor: its Butterworth filter against scipy's, the frame its readings are in."""

import numpy as np
import pybullet as p

from workbench.cell import Cell
from workbench.cell.sensors import ButterworthFilter


def test_butterworth_matches_scipy():
    from scipy import signal

    x = np.random.default_rng(0).normal(size=(300, 6))
    f = ButterworthFilter(2, 30.0, 1000.0, 6)
    ours = np.array([f(row) for row in x])
    sos = signal.butter(2, 30.0, fs=1000.0, output="sos")
    ref, _ = signal.sosfilt(sos, x, axis=0, zi=signal.sosfilt_zi(sos)[:, :, None] * x[0])
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_the_wrench_is_in_the_palm_frame_named_on_tf(config):
    """Precision cell, m3 tilted 4° about x, at rest: the raw reading is the tool weight expressed
    in the axes of the frame the sensor names (``m3/palm``), so /wrench's ``frame`` is where it reads."""
    cfg = config("cell=precision")
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        m = cell.manipulators["m3"]
        m.move(rx=4.0)
        for _ in range(6000):
            cell.step()
            if m.settled():
                break
        for _ in range(300):
            cell.step()
        frames = {f: q for f, _, q in cell.frames()}
        assert m.sensor.frame == "m3/palm" and m.sensor.frame in frames
        rot = np.array(p.getMatrixFromQuaternion(frames[m.sensor.frame])).reshape(3, 3)
        weight = np.linalg.norm(m.sensor.raw[:3])
        down = rot.T @ np.array([0.0, 0.0, -1.0])  # gravity in the palm's axes
        assert abs(np.degrees(np.arctan2(down[1], down[2]))) > 3.5  # the palm is tilted
        np.testing.assert_allclose(m.sensor.raw[:3], weight * down, atol=0.5)  # mN
