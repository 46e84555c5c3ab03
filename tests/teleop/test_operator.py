"""The operator's guard rails, fed a key script in this process: a jog stopped at the force limit, one
past an axis limit refused."""

from __future__ import annotations

import re

import numpy as np

from tests.helpers import log_lines, run_keys
from workbench.experiments.precision.segments import segments as skill_segments
from workbench.record.reader import Recording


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
