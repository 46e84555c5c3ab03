"""Seed 001's precision cell and Algorithm 1 bookkeeping, on the real simulator."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.cell import Cell
from workbench.demo.attention import AttentionLog, Stage
from workbench.errors import ConfigError
from workbench.learn.actions import action_class


@pytest.fixture(scope="module")
def cell(config):
    cfg = config("experiment=precision_align")
    with Cell(cfg.physics, cfg.cell, seed=0) as c:
        c.settle(0.5)
        yield c


def test_action_classes_follow_the_attention_set():
    assert action_class(["Ip1", "Id1", "Ip2", "Id2"]) == "image_feature_guided"
    assert action_class(["Ip1", "Id2"]) == "image_feature_guided"
    assert action_class(["m", "f"]) == "force_constrained"
    assert action_class(["grip"]) == "grip"
    assert action_class(["glue"]) == "glue"
    for invalid in (["m"], ["Ip1", "m"], ["grip", "glue"], ["Ip1", "Ip2"]):
        with pytest.raises(ValueError, match="selects no action class"):
            action_class(invalid)
    with pytest.raises(ValueError, match="unknown variables"):
        action_class(["torque"])


def test_attention_log_opens_and_closes_segments():
    sent, clock = [], iter(np.arange(0.0, 10.0, 0.5))
    log = AttentionLog(lambda topic, payload: sent.append((topic, payload)), lambda: next(clock))
    log.attend(Stage("align", ("Ip1", "Id1", "Ip2", "Id2"), ("m1", "m3"), ("sleeve", "cavity")))
    log.state({"Ip1": [1, 2, 3, 4], "Id1": [90, 90], "Ip2": [5, 6, 7, 8], "Id2": [89, 91], "m": [0, 0, 0]})
    with pytest.raises(ValueError, match="unchanged"):
        log.attend(Stage("align again", ("Ip1", "Id1", "Ip2", "Id2"), ("m1",)))
    log.attend(Stage("insert", ("m", "f"), ("m1",)))
    with pytest.raises(ValueError, match="no value for attended"):
        log.state({"m": [0, 0, 0]})
    log.close()
    topics = [t for t, _ in sent]
    assert topics == ["/demo/attention", "/demo/segment", "/demo/state", "/demo/segment", "/demo/attention",
                      "/demo/segment", "/demo/segment"]
    state = sent[2][1]
    assert state["segment"] == 0 and state["t"] == 0 and "m" not in state  # only attended variables
    closes = [p for t, p in sent if t == "/demo/segment" and p["event"] == "close"]
    assert [c["steps"] for c in closes] == [1, 0] and closes[0]["action_class"] == "image_feature_guided"


def test_precision_cell_modules(cell):
    m3 = cell.manipulators["m3"]
    q, _ = m3.joint_positions()
    assert abs(q[0]) < 2e-3  # the standing lift holds its load (gravity feed-forward of a turned base)
    weight = (0.1 + cell.parts["cavity"].spec.mass) * 9810  # flange + cavity, mN
    assert abs(np.linalg.norm(m3.sensor.filtered[:3]) - weight) < 5.0
    io = cell.io()
    assert io["gripper1"]["holding"] == "sleeve" and io["gripper2"]["holding"] == "needle"
    assert io["holder"]["holding"] == "cavity" and io["glue"] == {"on": False, "volume_nl": 0.0}
    sleeve, cavity = cell.parts["sleeve"], cell.parts["cavity"]
    assert abs(sleeve.pose()[0][0] - cavity.pose()[0][0]) < 0.01  # the sleeve hangs above the cavity
    assert cavity.spec.extra["radius"] == 1.35 and len(cavity.spec.shapes) == 2  # chamfer frustum + cylinder


def test_dispenser_counts_the_volume(cell):
    glue = cell.dispensers["glue"]
    glue.on = True
    cell.settle(0.5)
    glue.on = False
    cell.settle(0.1)
    assert cell.io()["glue"]["volume_nl"] == pytest.approx(0.5 * glue.cfg.rate, rel=1e-6)


def _sharpness(image) -> float:
    gray = image.mean(axis=2)
    return float(np.abs(np.diff(gray, axis=1)).max())


def test_depth_of_field_blurs_out_of_focus(cell):
    side = cell.cameras["side"]
    sharp = side.render(cell.lights)
    focus = cell.manipulators["focus_side"]
    focus.move(f=-2.0)  # the microscope 2 mm back: the objects 2 mm outside its focus
    cell.settle(1.5)
    blurred = side.render(cell.lights)
    focus.move(f=0.0)
    cell.settle(1.5)
    assert _sharpness(blurred) < 0.5 * _sharpness(sharp)


def test_bad_precision_config(config):
    cfg = config("experiment=precision_align", "cell.dispensers.glue.tool=nozzle")
    with pytest.raises(ConfigError, match="cell.dispensers.glue.tool"):
        Cell(cfg.physics, cfg.cell)
    cfg = config("experiment=precision_align", "cell.parts.sleeve.held_by=m3")
    with pytest.raises(ConfigError, match="cell.parts.sleeve.held_by"):
        Cell(cfg.physics, cfg.cell)
    cfg = config("experiment=precision_align", "cell.parts.cavity.chamfer=2.0")
    with pytest.raises(ConfigError, match="cell.parts.cavity.chamfer"):
        Cell(cfg.physics, cfg.cell)


def test_fundamental_matrix_of_the_microscopes(cell):
    """F between the side (image 1) and mid (image 2) views, from the calibration and re-estimated
    by cv2.findFundamentalMat from correspondences, agree; and eq. 11 recovers v1."""
    from workbench.vision.epipolar import (epipolar_distance, fundamental_from_matches,
                                           fundamental_from_projections, projection)
    from workbench.vision.frames import EpipolarState, ReferenceFrame

    side, mid = cell.cameras["side"], cell.cameras["mid"]
    F = fundamental_from_projections(projection(side), projection(mid))
    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-2, 2, (80, 2)), rng.uniform(23.5, 28.5, 80)]  # the microscopes' shared view
    x1, x2 = side.project(pts), mid.project(pts)
    assert epipolar_distance(F, x1, x2).max() < 1e-6
    F_cv = fundamental_from_matches(x1[:60], x2[:60])
    assert epipolar_distance(F_cv, x1[60:], x2[60:]).max() < 1e-3  # held-out points on their lines
    frames = [ReferenceFrame(150.0, 170.0, 91.0), ReferenceFrame(165.0, 160.0, 89.5)]
    state = EpipolarState(F, *frames)
    full = np.c_[frames[0].to_frame(x1), frames[1].to_frame(x2)]
    assert np.abs(state.complete(state.reduce(full))[:, 1] - full[:, 1]).max() < 1e-6


def test_coil_demonstration_avoids_the_cantilever(config):
    """Section VII.C: the teacher brings the coil down beside the bracket, in under the cantilever
    and inserts it over the magnet, touching neither the cantilever nor its post."""
    import pybullet as p

    from workbench.demo.precision_teacher import PrecisionTeacher

    cfg = config("experiment=precision_coil")
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        teacher = PrecisionTeacher(cell, cfg, np.random.default_rng([0, 0, 1]), 0)
        movers = [cell.parts["coil"].body, cell.manipulators["m1"].body]
        obstacles = [cell.parts[n].body for n in ("cantilever", "post")]
        touched = []

        def tick():
            cell.step()
            if cell.step_count % 20 == 0:
                touched.extend(1 for a in movers for b in obstacles
                               if p.getContactPoints(a, b, physicsClientId=cell.client))

        result = teacher.run(tick, lambda name: None, lambda *a: None)
        assert result["inserted"], result
        assert not touched
        coil, magnet = cell.parts["coil"], cell.parts["magnet"]
        assert np.linalg.norm(np.subtract(coil.pose()[0][:2], magnet.pose()[0][:2])) < 0.03  # over the magnet
        assert coil.pose()[0][2] < magnet.top  # covering it
