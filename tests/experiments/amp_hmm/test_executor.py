"""Each AMP instruction's effect on the real modular cell (seed 000), read back from the simulator.

The cells are the amp_hmm experiment's: the experiment's ``teacher(cfg, demo)`` reshapes the target and basal
parts for demo ``demo``'s part and its demo teaches the templates with both parts at their nominal
poses, as a run does. The tests then put parts and modules where an instruction needs them
(teleporting axes rather than driving there, to keep the file fast), execute the instruction and
check what it did to the bodies, axes, lights and images.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from tests.conftest import make_config
from workbench.experiments.amp_hmm import parse
from workbench.experiments.amp_hmm.executor import SWITCH_S
from workbench.experiments.amp_hmm.language import Instruction
from workbench.cell import Cell
from workbench.cell.kinematics import Kinematics
from workbench.experiment import for_config

CYLINDER, TIGHT, BOX = 2, 4, 10  # demo indices: part03 (a cylinder), part05 (tight fit, insert2), part11 (a box)


# -- helpers ------------------------------------------------------------------------------------
def _make(cfg, demo: int, stem, edit=None):
    """A cell for demo ``demo`` with its executor (templates taught), both parts back at their
    nominal poses; ``edit(cell_cfg)`` may change the cell config first."""
    cell_cfg, make = for_config(cfg).teacher(cfg, demo)
    if edit is not None:
        edit(cell_cfg)
    cell = Cell(cfg.physics, cell_cfg, seed=0)
    ex = make(cell, np.random.default_rng(0), stem).executor
    ex.tick = cell.step
    for name in ("target", "basal"):
        part = cell.parts[name]
        part.place(part.cfg.position, part.cfg.yaw)
    cell.reset_clock()
    return cell, ex


def _wrap(deg: float, period: float = 360.0) -> float:
    return (deg + period / 2) % period - period / 2


def _teleport(m, **targets: float) -> None:
    """Put axes (config units) at rest at a position: joint, servo reference and target at once."""
    for axis, value in targets.items():
        i = m.axis_names.index(axis)
        s = m.servos[i]
        s.ref = s.target = s.quantize(value * s.scale)
        s.ref_vel = 0.0
        p.resetJointState(m.body, m.dof[i], s.ref, 0.0, physicsClientId=m.client)


def _encoder(m, axis: str) -> float:
    """What the axis reports (config units), from the simulated joint."""
    s = m.servo(axis)
    return s.to_config_units(s.encoder(m.joint_positions()[0][m.axis_names.index(axis)]))


def _mapped(ex, but: int | None = None) -> dict[int, float]:
    """Every numbered axis's encoder (but one)."""
    out = {}
    for number, where in ex.amp.axes.items():
        name, axis = where.split("/")
        if number != but:
            out[number] = _encoder(ex.cell.manipulators[name], axis)
    return out


def _targets(ex, but: int | None = None) -> dict[int, float]:
    """Every numbered axis's commanded position (config units, but one)."""
    out = {}
    for number, where in ex.amp.axes.items():
        name, axis = where.split("/")
        if number != but:
            s = ex.cell.manipulators[name].servo(axis)
            out[number] = s.to_config_units(s.target)
    return out


def _yaw(m) -> float:
    """World yaw (deg) of the manipulator's palm (its last link if none), from the simulator."""
    link = m.palm_link if m.palm_link is not None else len(m.links) - 1
    orn = p.getLinkState(m.body, link, computeForwardKinematics=1, physicsClientId=m.client)[5]
    return math.degrees(p.getEulerFromQuaternion(orn)[2])


def _run(ex, text: str) -> list[dict]:
    """Execute every instruction of a script text (its @point lines become taught points)."""
    script = parse(text, source="test", taught=ex.points)
    ex.points.update(script.points)
    return [ex.execute(instruction, i, "test") for i, instruction in enumerate(script)]


def _ok(ex, text: str) -> list[dict]:
    records = _run(ex, text)
    bad = [(r["name"], r["args"], r["error"]) for r in records if r["outcome"] != "ok"]
    assert not bad, bad
    return records


def _aemm_axis(cell, tcp_z: float) -> float:
    """Axis 5 position (mm) for an AEMM TCP height."""
    kin = Kinematics(cell.cfg.manipulators["aemm"])
    return tcp_z - kin.forward([0.0] * len(kin.axes))[0][2]


def _hold_in_aemm(cell, ex, teach, xy, bottom: float, yaw: float = 0.0) -> None:
    """The AEMM holds the target with its bottom at ``bottom`` mm (a scaffold weld keeps the part
    in the air while the fingers close, then goes)."""
    target = cell.parts["target"]
    length, offset = target.spec.extra["height"], target.spec.extra["bottom_offset"]
    _teleport(cell.manipulators["aemm"], z=_aemm_axis(cell, bottom + length - teach.aemm_grip_depth))
    pos, orn = (xy[0], xy[1], bottom + offset), p.getQuaternionFromEuler((0, 0, math.radians(yaw)))
    p.resetBasePositionAndOrientation(target.body, pos, orn, physicsClientId=cell.client)
    p.resetBaseVelocity(target.body, (0, 0, 0), (0, 0, 0), physicsClientId=cell.client)
    scaffold = p.createConstraint(target.body, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0), (0, 0, 0), pos,
                                  childFrameOrientation=orn, physicsClientId=cell.client)
    try:
        assert _ok(ex, "IO aemm on")[0]["result"] == {"holding": "target"}
    finally:
        p.removeConstraint(scaffold, physicsClientId=cell.client)
    cell.settle(0.05)


def _offset(cell, period: float) -> np.ndarray:
    """The true basal-minus-target offset: dx, dy (mm) and dyaw (deg, modulo the symmetry)."""
    target, basal = cell.parts["target"], cell.parts["basal"]
    d = np.subtract(basal.pose()[0][:2], target.pose()[0][:2])
    return np.r_[d, _wrap(basal.yaw() - target.yaw(), period)]


# -- fixtures -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cfg():
    return make_config("experiment=amp_hmm")


@pytest.fixture(scope="module")
def shared(cfg, tmp_path_factory):
    """One cylinder-part cell for the tests that leave it usable (each sets what it relies on)."""
    cell, ex = _make(cfg, CYLINDER, tmp_path_factory.mktemp("shared") / "demo")
    yield cell, ex
    cell.close()


@pytest.fixture
def fresh(cfg, tmp_path):
    """A new cell per call, closed after the test: fresh(demo, edit=None) -> (cell, executor)."""
    made = []

    def make(demo: int = CYLINDER, edit=None):
        made.append(_make(cfg, demo, tmp_path / f"demo_{len(made)}", edit))
        return made[-1]

    yield make
    for cell, _ in made:
        cell.close()


# -- kinematics ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["mjrm", "aemm", "cam", "mam"])
def test_forward_kinematics_is_where_the_simulator_puts_the_tcp(shared, name):
    cell, _ = shared
    m = cell.manipulators[name]
    kin = Kinematics(cell.cfg.manipulators[name])
    link = m.palm_link if m.palm_link is not None else len(m.links) - 1
    rng = np.random.default_rng(0)
    try:
        for _ in range(5):
            q = rng.uniform(kin.limits[:, 0], kin.limits[:, 1])
            for j, s, v in zip(m.dof, m.servos, q):
                p.resetJointState(m.body, j, v * s.scale, 0.0, physicsClientId=cell.client)
            pos, rot = kin.forward(q)
            assert m.tcp() == pytest.approx(pos, abs=1e-4)  # PyBullet's link states are float32
            orn = p.getLinkState(m.body, link, computeForwardKinematics=1, physicsClientId=cell.client)[5]
            assert np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3) == pytest.approx(rot, abs=1e-6)
    finally:
        for j, s in zip(m.dof, m.servos):
            p.resetJointState(m.body, j, s.ref, 0.0, physicsClientId=cell.client)


@pytest.mark.parametrize("xyz, yaw", [((150.0, 100.0, 300.0), 30.0), ((-257.0, -4.0, 35.0), -38.0),
                                      ((-50.0, 60.0, 240.0), 0.0), ((150.0, 0.0, 101.0), 135.0)])
def test_solve_reaches_the_point_and_the_yaw_within_the_limits(shared, xyz, yaw):
    cell, ex = shared
    kin = ex.kinematics
    q = kin.solve(xyz, yaw, [0.0] * len(kin.axes))
    pos, rot = kin.forward(list(q.values()))
    assert pos == pytest.approx(xyz, abs=1e-3)
    assert _wrap(math.degrees(math.atan2(rot[1, 0], rot[0, 0])) - yaw) == pytest.approx(0.0, abs=1e-3)
    assert all(lo <= v <= hi for v, (lo, hi) in zip(q.values(), kin.limits))
    with pytest.raises(ValueError, match="no axis positions within the limits reach"):
        kin.solve((xyz[0], xyz[1], 900.0), yaw, list(q.values()))


# -- RobotMove ----------------------------------------------------------------------------------
def test_robot_move_puts_the_tcp_on_the_taught_point(shared):
    cell, ex = shared
    m = ex.robot
    for point, (x, y, z, yaw), speed in (("p1", (150.0, 100.0, 300.0, 30.0), ""),
                                         ("p2", (100.0, 60.0, 280.0, -20.0), " speed=50")):
        record = _ok(ex, f"@point {point} {x} {y} {z} {yaw}\nRobotMove {point}{speed}")[0]
        assert m.tcp() == pytest.approx([x, y, z], abs=0.02)
        assert _wrap(_yaw(m) - yaw) == pytest.approx(0.0, abs=0.02)
        assert record["result"]["tcp_mm"] == pytest.approx(m.tcp(), abs=1e-3)
        assert record["end"] > record["start"]


def test_robot_move_to_an_unknown_point_fails_and_names_the_taught_ones(shared):
    cell, ex = shared
    targets, t0 = [s.target for s in ex.robot.servos], cell.time
    record = ex.execute(Instruction("RobotMove", {"point": "nowhere", "speed": None}, 1), 0, "test")  # parse refuses it
    assert record["outcome"] == "failed" and "unknown point 'nowhere'" in record["error"]
    assert ex.points and all(name in record["error"] for name in ex.points)
    assert [s.target for s in ex.robot.servos] == targets and cell.time == t0


def test_robot_move_out_of_reach_fails_where_the_robot_is(shared):
    cell, ex = shared
    tcp, targets = ex.robot.tcp(), [s.target for s in ex.robot.servos]
    record = _run(ex, "@point sky 150 100 900 0\nRobotMove sky")[0]
    assert record["outcome"] == "failed"
    assert "no axis positions within the limits reach [150.0, 100.0, 900.0] mm" in record["error"]
    assert ex.robot.tcp() == pytest.approx(tcp, abs=1e-6) and [s.target for s in ex.robot.servos] == targets
    # a vision-frame point before any tray_pose
    record = _run(ex, "@point grip_here 0 0 35 0 vision\nRobotMove grip_here")[0]
    assert record["outcome"] == "failed" and "ImageProcessing tray_pose, which has not run" in record["error"]


# -- AxisMove -----------------------------------------------------------------------------------
@pytest.mark.parametrize("axis, delta, speed", [(1, 2.0, None), (2, -1.5, None), (3, 1.5, None), (4, 60.0, 50.0),
                                                (5, -30.0, None), (6, -45.0, None), (7, 5.0, None)])
def test_axis_move_drives_its_axis_only(shared, axis, delta, speed):
    cell, ex = shared
    m, name, servo = ex.axis(axis)
    start, others = _encoder(m, name), _targets(ex, but=axis)
    lo, hi = (servo.to_config_units(v) for v in (servo.lower, servo.upper))
    goal = start + delta if lo <= start + delta <= hi else start - delta
    record = _ok(ex, f"AxisMove {axis} {goal:.4f}" + (f" speed={speed:g}" if speed else ""))[0]
    assert _encoder(m, name) == pytest.approx(goal, abs=0.0101)  # an axis settles to 0.01 mm or deg
    assert record["result"]["position"] == pytest.approx(goal, abs=1e-9)
    assert _targets(ex, but=axis) == others  # the other axes were not commanded
    assert _mapped(ex, but=axis) == pytest.approx(others, abs=0.0101)  # and stay where they settled
    if speed:  # a velocity-limited move takes at least distance / speed
        assert record["end"] - record["start"] >= abs(delta) / (servo.vmax / servo.scale * speed / 100.0)


def test_axis_and_io_device_the_cell_does_not_map_fail(fresh):
    def unmap(cell_cfg):
        cell_cfg.amp.axes.pop(7)
        cell_cfg.amp.io.pop("screwdriver")

    cell, ex = fresh(CYLINDER, edit=unmap)
    cam_x = _encoder(cell.manipulators["cam"], "x")
    axis, io = _run(ex, "AxisMove 7 5\nIO screwdriver on")
    assert axis["outcome"] == "failed" and axis["error"] == "axis 7 is not mapped in cell.amp.axes"
    assert io["outcome"] == "failed" and io["error"] == "IO device 'screwdriver' is not mapped in cell.amp.io"
    assert _encoder(cell.manipulators["cam"], "x") == cam_x and cell.switches["screwdriver"] is False


# -- IO -----------------------------------------------------------------------------------------
def test_io_manipulator_holds_the_part_between_its_fingers_and_lets_it_go(fresh, cfg):
    cell, ex = fresh(CYLINDER)
    target, g = cell.parts["target"], ex.robot.gripper
    (x, y, z0), _ = target.pose()
    grip = target.top - cfg.amp.teach.grip_depth
    _teleport(ex.robot, **ex.kinematics.solve((x, y, grip), 0.0, ex._robot_targets()))
    cell.settle(0.05)
    record = _ok(ex, "IO manipulator on")[0]
    assert record["result"] == {"holding": "target"} and g.grasped == "target"
    assert cell.io()[g.cfg.name]["closed"] is True and cell.io()[g.cfg.name]["holding"] == "target"
    _ok(ex, f"@point up {x} {y} {grip + 20} 0\nRobotMove up")
    assert target.pose()[0][2] - z0 == pytest.approx(20.0, abs=0.05)  # carried up with the fingers
    _ok(ex, f"@point down {x} {y} {grip} 0\nRobotMove down\nIO manipulator off")
    assert g.grasped is None and cell.io()[g.cfg.name]["holding"] == ""
    assert g.width() == pytest.approx(2 * g.cfg.stroke, abs=0.1)  # open
    _ok(ex, "RobotMove up")
    assert np.array(target.pose()[0]) == pytest.approx([x, y, z0], abs=0.05)  # left in the tray


def test_io_manipulator_on_with_nothing_between_the_fingers_fails(shared):
    cell, ex = shared
    g = ex.robot.gripper
    record = _run(ex, "IO manipulator on")[0]
    assert record["outcome"] == "failed" and "closed on nothing" in record["error"]
    assert g.grasped is None and g.width() < 0.1  # closed all the way
    _ok(ex, "IO manipulator off")
    assert g.width() == pytest.approx(2 * g.cfg.stroke, abs=0.1)


def test_io_aemm_takes_the_part_out_of_the_hole_and_leaves_it_there(fresh, cfg):
    cell, ex = fresh(CYLINDER)
    target, basal, g = cell.parts["target"], cell.parts["basal"], cell.manipulators["aemm"].gripper
    bx, by, _ = basal.pose()[0]
    seated = (bx, by, basal.support()[2] + target.spec.extra["bottom_offset"])  # through the hole onto the plate
    p.resetBasePositionAndOrientation(target.body, seated, (0, 0, 0, 1), physicsClientId=cell.client)
    cell.settle(0.1)
    grip = _aemm_axis(cell, target.top - cfg.amp.teach.aemm_grip_depth)
    _teleport(cell.manipulators["aemm"], z=grip)
    cell.settle(0.05)
    assert _ok(ex, "IO aemm on")[0]["result"] == {"holding": "target"} and g.grasped == "target"
    _ok(ex, f"AxisMove 5 {grip + 20:.3f}")
    assert target.pose()[0][2] - seated[2] == pytest.approx(20.0, abs=0.05)  # out of the hole
    _ok(ex, f"AxisMove 5 {grip:.3f}\nIO aemm off\nAxisMove 5 {grip + 20:.3f}")
    assert g.grasped is None and cell.io()[g.cfg.name]["holding"] == ""
    assert np.array(target.pose()[0]) == pytest.approx(seated, abs=0.05)  # back in, and left there


def test_io_fixture_clamps_the_basal_part_to_the_mam(fresh):
    cell, ex = fresh(CYLINDER)
    basal, mam = cell.parts["basal"], cell.manipulators["mam"]

    def in_plate():  # the part's pose in the MAM plate's frame
        link = p.getLinkState(mam.body, mam.palm_link, computeForwardKinematics=1, physicsClientId=cell.client)
        inv = p.invertTransform(link[4], link[5])
        pos, orn = p.multiplyTransforms(*inv, *basal.pose())
        return np.r_[pos, math.degrees(p.getEulerFromQuaternion(orn)[2])]

    record = _ok(ex, "IO fixture on")[0]
    assert record["result"] == {"holding": "basal"} and cell.io()["fixture"] == {"closed": True, "holding": "basal"}
    world, relative, yaw = np.array(basal.pose()[0]), in_plate(), basal.yaw()
    _ok(ex, "AxisMove 1 3\nAxisMove 3 2")
    assert np.array(basal.pose()[0]) - world == pytest.approx([3.0, 0.0, 0.0], abs=0.011)  # moved with the stage
    assert basal.yaw() - yaw == pytest.approx(2.0, abs=0.011)
    assert in_plate() == pytest.approx(relative, abs=1e-3)  # and held where it lay on the plate
    assert _ok(ex, "IO fixture off")[0]["result"] == {"holding": ""}
    assert cell.io()["fixture"] == {"closed": False, "holding": ""}


def test_io_fixture_on_without_a_part_on_the_mam_fails(fresh):
    cell, ex = fresh(CYLINDER)
    basal = cell.parts["basal"]
    p.resetBasePositionAndOrientation(basal.body, (150.0, 150.0, basal.spec.extra["bottom_offset"]), (0, 0, 0, 1),
                                      physicsClientId=cell.client)  # on the table beside the MAM
    cell.settle(0.1)
    record = _run(ex, "IO fixture on")[0]
    assert record["outcome"] == "failed" and "no part on the fixture to clamp" in record["error"]
    assert cell.io()["fixture"] == {"closed": False, "holding": ""}


def test_io_screwdriver_switches_its_output(shared):
    cell, ex = shared
    for state, on in (("on", True), ("off", False)):
        record = _ok(ex, f"IO screwdriver {state}")[0]
        assert record["result"] == {"on": on} and cell.switches["screwdriver"] is on
        assert cell.io()["screwdriver"] == {"on": on}
        assert record["end"] - record["start"] == pytest.approx(SWITCH_S, abs=2 * cell.dt)


# -- LightSource --------------------------------------------------------------------------------
def test_light_source_lights_its_own_cam_camera_only(shared, cfg):
    cell, ex = shared
    _teleport(cell.manipulators["cam"], y=cfg.amp.teach.cam_in, x=0.0)  # on the assembly axis
    _teleport(cell.manipulators["aemm"], z=_aemm_axis(cell, cfg.amp.teach.aemm_ready_z))  # out of the way
    upper, lower, tray = ex._camera("upper"), ex._camera("lower"), ex._camera("tray")
    tray_image = tray.render(cell.lights)
    try:
        _ok(ex, "LightSource upper 0\nLightSource lower 0")
        assert upper.render(cell.lights).max() == 0 and lower.render(cell.lights).max() == 0  # black
        _ok(ex, "LightSource lower 0.5")
        dim = lower.render(cell.lights)
        assert dim.mean() > 10 and upper.render(cell.lights).max() == 0
        record = _ok(ex, "LightSource lower 1")[0]
        bright = lower.render(cell.lights)
        assert bright.mean() > 1.5 * dim.mean() and upper.render(cell.lights).max() == 0
        assert record["result"] == {"intensity": 1.0} and cell.lights[ex.amp.lights["lower"]].intensity == 1.0
        _ok(ex, "LightSource upper 1")
        assert upper.render(cell.lights).mean() > 10 and np.array_equal(lower.render(cell.lights), bright)
        assert cell.io()["lights"][ex.amp.lights["upper"]] == 1.0
        assert np.array_equal(tray.render(cell.lights), tray_image)  # the tray has its own light
    finally:
        _ok(ex, "LightSource upper 0\nLightSource lower 0")


# -- ImageProcessing tray_pose, RobotAdjusting --------------------------------------------------
TRAY_POSES = [pytest.param(CYLINDER, (3.0, -4.0), 0.0, id="cylinder"),
              pytest.param(BOX, (-5.0, 2.5), 27.0, id="box"),
              pytest.param(BOX, (0.26, -6.15), 9.9, id="box-hard-yaw")]  # the worst yaw of 12 random poses


def _in_tray(cell, xy, yaw):
    target = cell.parts["target"]
    target.place(np.asarray(target.cfg.position) + xy, target.cfg.yaw + yaw)
    cell.reset_clock()
    return target


@pytest.mark.parametrize("demo, xy, yaw", TRAY_POSES)
def test_tray_pose_finds_the_part_where_the_simulator_has_it(fresh, demo, xy, yaw):
    cell, ex = fresh(demo)
    target = _in_tray(cell, xy, yaw)
    found = _ok(ex, "ImageProcessing tray_pose")[0]["result"]
    (x, y, _), _ = target.pose()
    # measured over 12 random tray poses each: <= 0.14 mm (cylinder), <= 0.24 mm and 1.9 deg (box)
    assert math.hypot(found["x_mm"] - x, found["y_mm"] - y) < 0.3
    if ex.symmetry < 360:  # a box: its yaw too, modulo its symmetry
        assert abs(_wrap(found["yaw_deg"] - target.yaw(), ex.symmetry)) < 2.5
    assert ex.vision.part["x_mm"] == pytest.approx(found["x_mm"], abs=1e-4)


def test_tray_pose_fails_with_the_tray_light_off(fresh):
    cell, ex = fresh(CYLINDER)
    for light in cell.cfg.cameras[ex.amp.cameras["tray"]].lights:
        cell.lights[light].set(0.0)
    record = _run(ex, "ImageProcessing tray_pose")[0]
    assert record["outcome"] == "failed" and "found no match of the part in the tray" in record["error"]
    assert ex.vision.part is None


@pytest.mark.parametrize("demo, xy, yaw", TRAY_POSES[:2])
def test_robot_adjusting_puts_the_gripper_over_the_part_found(fresh, cfg, demo, xy, yaw):
    cell, ex = fresh(demo)
    target = _in_tray(cell, xy, yaw)
    found = _ok(ex, "ImageProcessing tray_pose")[0]["result"]
    height = cfg.amp.teach.tray_above_z
    _teleport(ex.robot, **ex.kinematics.solve((-260.0, 0.0, height), 0.0, ex._robot_targets()))
    cell.settle(0.05)
    record = _ok(ex, "RobotAdjusting")[0]
    tcp = ex.robot.tcp()
    assert tcp[:2] == pytest.approx([found["x_mm"], found["y_mm"]], abs=0.02)
    assert math.hypot(*(tcp[:2] - np.array(target.pose()[0][:2]))) < 0.3  # over the real part
    assert tcp[2] == pytest.approx(height, abs=0.02)  # at the same height
    assert _wrap(_yaw(ex.robot) - found["yaw_deg"], ex.symmetry) == pytest.approx(0.0, abs=0.05)
    assert record["result"]["tcp_mm"] == pytest.approx(tcp, abs=1e-3)


def test_the_adjusting_instructions_need_a_measurement(shared):
    cell, ex = shared
    ex.vision.part = ex.vision.error = None
    robot, mam = [s.target for s in ex.robot.servos], _targets(ex)
    adjusting, adjust = _run(ex, "RobotAdjusting\nAdjustWithResult")
    assert adjusting["outcome"] == "failed" and "needs a result of ImageProcessing tray_pose" in adjusting["error"]
    assert adjust["outcome"] == "failed" and "needs a result of ImageProcessing pose_error" in adjust["error"]
    assert [s.target for s in ex.robot.servos] == robot and _targets(ex) == mam


# -- ImageProcessing pose_error, AdjustWithResult -----------------------------------------------
@pytest.mark.parametrize("demo, target_xy, basal_xy, basal_yaw", [
    pytest.param(CYLINDER, (0.02, -0.01), (0.22, -0.26), 0.0, id="cylinder"),
    pytest.param(BOX, (0.02, -0.02), (0.2, -0.08), 1.8, id="box")])
def test_pose_error_measures_the_offset_and_adjust_with_result_removes_it(fresh, cfg, demo, target_xy, basal_xy,
                                                                          basal_yaw):
    """The demo's alignment: the basal part clamped on the MAM within its placement error, the
    target held by the AEMM above the CAM at the working distance, both lights on."""
    teach = cfg.amp.teach
    cell, ex = fresh(demo)
    target, basal = cell.parts["target"], cell.parts["basal"]
    basal.place(np.asarray(basal.cfg.position) + basal_xy, basal.cfg.yaw + basal_yaw)
    cell.settle(0.05)
    _ok(ex, "IO fixture on")
    x0, y0, _ = cell.cfg.manipulators["aemm"].base
    _hold_in_aemm(cell, ex, teach, (x0 + target_xy[0], y0 + target_xy[1]), teach.measure_z)
    _teleport(cell.manipulators["cam"], y=teach.cam_in, x=0.0)
    cell.settle(0.05)
    true = _offset(cell, ex.symmetry)
    error = _ok(ex, f"LightSource upper {teach.light}\nLightSource lower {teach.light}\n"
                    "ImageProcessing pose_error")[-1]["result"]
    # measured over 6 demo-like placements each: <= 0.02 mm (cylinder), <= 0.04 mm (box); the
    # basal part's offset reads 2-5 % short, the target's true; a box's yaw within 1 deg reads ~0
    assert math.hypot(error["dx_mm"] - true[0], error["dy_mm"] - true[1]) < 0.05
    if ex.symmetry < 360:
        assert error["dyaw_deg"] == pytest.approx(true[2], abs=0.5)
    held, axes = np.array(target.pose()[0][:2]), _targets(ex)
    moved = _ok(ex, "AdjustWithResult")[0]["result"]["moved"]  # the MAM axes' new positions
    assert [moved[k] for k in "123"] == pytest.approx(
        [axes[1] - error["dx_mm"], axes[2] - error["dy_mm"], axes[3] - error["dyaw_deg"]], abs=1e-4)
    after = _offset(cell, ex.symmetry)
    assert math.hypot(*after[:2]) < 0.04  # measured: <= 0.035 mm after one adjustment
    if ex.symmetry < 360:
        assert abs(after[2]) < 0.5
    assert np.array(target.pose()[0][:2]) == pytest.approx(held, abs=0.005)  # the MAM moved, not the target
    assert ex.vision.error is None  # used up
    dark = _run(ex, "LightSource upper 0\nLightSource lower 0\nImageProcessing pose_error")[-1]
    assert dark["outcome"] == "failed" and "found no match" in dark["error"]


# -- ForceControlAxis ---------------------------------------------------------------------------
def _force_log(cell, ex) -> list[float]:
    """Record the force sensor's filtered |Fz| change (N) at every tick from now on."""
    sensor = cell.manipulators[ex.amp.force_sensor].sensor
    tare, log = sensor.filtered[2], []

    def tick():
        cell.step()
        log.append(abs(sensor.filtered[2] - tare) * 1e-3)

    ex.tick = tick
    return log


def test_force_control_axis_in_free_air_reaches_its_goal_at_its_speed(shared):
    cell, ex = shared
    aemm = cell.manipulators["aemm"]
    _teleport(aemm, z=-200.0)  # the AEMM's fingers 30 mm above the basal part
    cell.settle(0.05)
    others = _targets(ex, but=5)
    record = _ok(ex, "ForceControlAxis 5 -222 0.2 6 speed=50")[0]
    assert _encoder(aemm, "z") == pytest.approx(-222.0, abs=0.01)
    assert record["result"]["peak_force_n"] < 0.2  # nothing touched
    assert record["end"] - record["start"] >= 22.0 / (120.0 * 0.5) - 0.01  # 50 % of 120 mm/s
    assert _targets(ex, but=5) == others and _mapped(ex, but=5) == pytest.approx(others, abs=0.0101)


def _press(cfg, stem, offset_x: float, timeout: float):
    """insert2 of the tight-fit part: the AEMM holds it 1 mm above the hole's entry (offset along
    x) and presses it down to the seated position under force control."""
    teach = cfg.amp.teach
    cell, ex = _make(cfg, TIGHT, stem)
    target, basal = cell.parts["target"], cell.parts["basal"]
    _ok(ex, "IO fixture on")
    bx, by, _ = basal.pose()[0]
    _hold_in_aemm(cell, ex, teach, (bx + offset_x, by), basal.top + teach.entry_gap)
    seated = _aemm_axis(cell, basal.support()[2] + target.spec.extra["height"] - teach.aemm_grip_depth)
    fmin, fmax = teach.force_band
    ex.timeout = timeout
    basal_at, log = np.array(basal.pose()[0]), _force_log(cell, ex)
    record = _run(ex, f"ForceControlAxis 5 {seated:.3f} {fmin} {fmax} speed={teach.insert_speed}")[0]
    out = dict(record=record, log=log, fmax=fmax, seated=seated, axis=_encoder(cell.manipulators["aemm"], "z"),
               bottom=target.pose()[0][2] - target.spec.extra["bottom_offset"], plate=basal.support()[2],
               basal_top=basal.top, basal_moved=float(np.linalg.norm(np.array(basal.pose()[0]) - basal_at)))
    cell.close()
    return out


def test_force_control_axis_presses_a_tight_fit_home_within_the_force_band(cfg, tmp_path):
    press = _press(cfg, tmp_path / "demo", 0.0, timeout=5.0)
    record = press["record"]
    assert record["outcome"] == "ok", record["error"]
    assert record["result"]["peak_force_n"] <= press["fmax"] and max(press["log"]) <= press["fmax"]  # measured 1.2 N
    assert press["axis"] == pytest.approx(press["seated"], abs=0.01)
    assert press["bottom"] == pytest.approx(press["plate"], abs=0.05)  # seated on the MAM plate


@pytest.fixture(scope="module")
def blocked(cfg, tmp_path_factory):
    """The same press with the part 1.5 mm off the hole: it lands on the basal part's top."""
    return _press(cfg, tmp_path_factory.mktemp("blocked") / "demo", 1.5, timeout=2.0)


def test_force_control_axis_blocked_fails_on_the_obstacle(blocked):
    record = blocked["record"]
    assert record["outcome"] == "failed"
    assert "stopped short of" in record["error"] and "force band [0.2, 6.0] N" in record["error"]
    assert blocked["bottom"] > blocked["basal_top"] - 0.05  # stopped on top: not pushed through
    assert blocked["basal_moved"] < 0.05  # the clamped basal part not shoved (measured 0.019 mm: the MAM servos give)


def test_force_control_axis_blocked_keeps_the_force_near_force_max(blocked):
    """The gain runs continuously through force_max (measured peak 6.2 N for a 6 N band)."""
    assert max(blocked["log"]) <= 1.5 * blocked["fmax"]


def test_force_control_axis_blocked_gives_up_about_a_second_after_it_stalls(blocked):
    """Steps in which the reference does not get further count as stalled (fails at ~1.2 s)."""
    record = blocked["record"]
    assert record["end"] - record["start"] < 1.6  # the stall rule: no progress for 1 s (timeout here 2 s)
