"""The force sensor's Butterworth filter against scipy's."""

import numpy as np

from workbench.cell.sensors import ButterworthFilter


def test_butterworth_matches_scipy():
    from scipy import signal

    x = np.random.default_rng(0).normal(size=(300, 6))
    f = ButterworthFilter(2, 30.0, 1000.0, 6)
    ours = np.array([f(row) for row in x])
    sos = signal.butter(2, 30.0, fs=1000.0, output="sos")
    ref, _ = signal.sosfilt(sos, x, axis=0, zi=signal.sosfilt_zi(sos)[:, :, None] * x[0])
    np.testing.assert_allclose(ours, ref, atol=1e-12)
