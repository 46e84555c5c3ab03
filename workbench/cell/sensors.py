"""Six-axis force/torque sensor on a fixed joint, with a streaming Butterworth low-pass."""

from __future__ import annotations

import numpy as np
import pybullet as p
from scipy import signal


class ButterworthFilter:
    """Causal low-pass over a vector signal, one sample at a time (scipy second-order sections)."""

    def __init__(self, order: int, cutoff_hz: float, fs: float, channels: int):
        if not 0 < cutoff_hz < fs / 2:
            raise ValueError(f"cutoff_hz must lie in (0, {fs / 2}) for a {fs} Hz signal, got {cutoff_hz}")
        self.sos = signal.butter(order, cutoff_hz, fs=fs, output="sos")
        self.zi: np.ndarray | None = None  # (sections, 2, channels), transposed direct form II
        self.channels = channels

    def __call__(self, x: np.ndarray) -> np.ndarray:
        # the same recursion as scipy.signal.sosfilt, for one sample (sosfilt's per-call cost
        # is ~50x this on 6 channels)
        y = np.asarray(x, float).reshape(self.channels)
        if self.zi is None:  # start at rest on the first sample instead of ringing up from zero
            self.zi = signal.sosfilt_zi(self.sos)[:, :, None] * y[None, None, :]
        for (b0, b1, b2, _, a1, a2), z in zip(self.sos, self.zi):
            out = b0 * y + z[0]
            z[0] = b1 * y - a1 * out + z[1]
            z[1] = b2 * y - a2 * out
            y = out
        return y


class ForceTorqueSensor:
    """Reads the reaction of the palm's fixed joint: the wrench the tool side (tool weight, payload,
    contacts) exerts on the sensor, in the sensor (palm) frame, in mN and mN·mm. ``frame``: that
    frame's name in the recordings' /tf (the palm link's, e.g. ``m3/palm``); the torque is about
    its origin."""

    def __init__(self, client: int, body: int, joint: int, cfg, dt: float, frame: str):
        self.client, self.body, self.joint = client, body, joint
        self.name, self.frame = cfg.name, frame
        p.enableJointForceTorqueSensor(body, joint, True, physicsClientId=client)
        self.filter = ButterworthFilter(cfg.filter.order, cfg.filter.cutoff_hz, 1.0 / dt, 6)
        self.raw = np.zeros(6)
        self.filtered = np.zeros(6)

    def update(self) -> None:
        reaction = p.getJointState(self.body, self.joint, physicsClientId=self.client)[2]
        self.raw = -np.asarray(reaction, float)
        self.filtered = self.filter(self.raw)
