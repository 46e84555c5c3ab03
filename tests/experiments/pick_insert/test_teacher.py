"""The pick-and-insert teacher's demonstrations, as recorded: the wrist wrench through its phases."""

import numpy as np
import pytest

from tests.helpers import run_demos as _demos
from workbench.record.reader import Recording


def test_wrench_is_weight_in_free_air_and_larger_in_contact(recorded_run):
    with Recording.open(_demos(recorded_run)[0]) as rec:
        w = rec.table("/wrench/wrist/filtered")
        events = rec.events()
        phases = events[events.event == "phase"]
        start = dict(zip(phases.phase, phases.index))  # phase -> its start (s of sim time)
        carry = w[(w.index > start["carry"] + 0.3) & (w.index < start["align"])]
        # palm + 2 fingers (0.1 kg each) + peg (0.02 kg) hanging from the sensor
        assert carry.fz.median() == pytest.approx(-0.32 * 9.81, rel=0.02)
        insert = w[(w.index >= start["insert"]) & (w.index < start["release"])]
        contact = insert.fz.max() - carry.fz.median()
        assert contact > 0.9 * 3.0  # N: a guarded move ends the insertion at 3 N (sampled at 500 Hz)
        free = np.hypot(carry.fx, carry.fy).max()
        assert free < 1.0 and np.hypot(insert.fx, insert.fy).max() > free
