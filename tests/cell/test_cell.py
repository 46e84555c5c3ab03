"""The cell's physics, servos, sensor and cameras, on the real PyBullet world: the gantry cell, the
modular cell's building blocks (supports, camera lighting and mirroring, ring fits) and seed 001's
precision cell's modules."""

import math

import cv2
import numpy as np
import pybullet as p
import pytest

from workbench.cell import Cell
from workbench.errors import ConfigError
from workbench.units import GRAVITY


def _peg_over_hole(config, offset_mm: float, tilt_deg: float = 0.0, chamfer: float = 0.0):
    """A peg held by a stiff spring-damper weld over the hole, pushed down by its servo target."""
    cfg = config(f"cell.parts.hole.chamfer={chamfer}")
    cell = Cell(cfg.physics, cfg.cell, seed=0)
    hole, peg = cell.parts["hole"], cell.parts["peg"]
    hx, hy = hole.pose()[0][:2]
    z0 = hole.top + peg.spec.extra["bottom_offset"] + 0.5
    orn = p.getQuaternionFromEuler((math.radians(tilt_deg), 0, 0))
    p.resetBasePositionAndOrientation(peg.body, (hx + offset_mm, hy, z0), orn, physicsClientId=cell.client)
    c = p.createConstraint(peg.body, -1, -1, -1, p.JOINT_FIXED, (0, 0, 0), (0, 0, 0),
                           (hx + offset_mm, hy, z0), childFrameOrientation=orn, physicsClientId=cell.client)
    p.changeConstraint(c, maxForce=20000.0, physicsClientId=cell.client)  # 20 N push, mN units
    for i in range(1, 1501):  # lower the weld 15 mm at 10 mm/s
        z = z0 - min(15.0, i * 0.01)
        p.changeConstraint(c, (hx + offset_mm, hy, z), orn, maxForce=20000.0, physicsClientId=cell.client)
        cell.step()
    depth = hole.top - (peg.pose()[0][2] - peg.spec.extra["bottom_offset"])
    forces = [pt[9] for pt in p.getContactPoints(peg.body, hole.body, physicsClientId=cell.client)]
    cell.close()
    return depth, sum(forces)


def test_aligned_peg_slides_in_without_contact_force(config):
    depth, force = _peg_over_hole(config, offset_mm=0.0)
    assert depth > 14.0  # 15 mm commanded, 0.1 mm diametral clearance
    assert force < 1.0  # mN: no wall contact


def test_misaligned_peg_is_stopped_with_measurable_force(config):
    # 0.3 mm lateral offset, sharp edge: the peg sits on the rim
    depth, force = _peg_over_hole(config, offset_mm=0.3)
    assert depth < 0.1
    assert force > 1000.0  # mN, the weld's push held by the rim


def test_chamfer_guides_a_slightly_offset_peg_in(config):
    depth, _ = _peg_over_hole(config, offset_mm=0.3, chamfer=0.5)
    assert depth > 5.0


def test_ft_sensor_reads_tool_weight_in_free_air(config):
    cfg = config()
    with Cell(cfg.physics, cfg.cell) as cell:
        cell.settle(0.3)
        m = cell.manipulators["gantry"]
        tool_mass = sum(p.getDynamicsInfo(m.body, link, physicsClientId=cell.client)[0]
                        for link in [m.palm_link, *m.finger_links])
        assert m.sensor.raw[2] == pytest.approx(-tool_mass * GRAVITY, rel=1e-3)
        assert np.abs(m.sensor.raw[:2]).max() < 1e-3


def test_axis_respects_velocity_limit_and_reaches_target(config):
    cfg = config()
    with Cell(cfg.physics, cfg.cell) as cell:
        m = cell.manipulators["gantry"]
        servo = m.servo("x")
        m.move(x=50.0)
        speeds = []
        for _ in range(1500):
            cell.step()
            speeds.append(abs(servo.ref_vel))
        assert max(speeds) <= servo.vmax + 1e-9
        assert m.joint_states()[0][1] == pytest.approx(0.050, abs=2e-6)  # m, within 2 resolutions


def test_commands_are_rounded_to_the_axis_resolution(config):
    cfg = config("cell.manipulators.gantry.axes.x.resolution=0.01")
    with Cell(cfg.physics, cfg.cell) as cell:
        m = cell.manipulators["gantry"]
        m.move(x=1.2345)
        assert m.servo("x").target == pytest.approx(1.23)


def test_light_intensity_changes_the_image(config):
    means = []
    for level in (0.2, 1.0):
        cfg = config(f"cell.lights.key.intensity={level}", f"cell.lights.fill.intensity={level}")
        with Cell(cfg.physics, cfg.cell) as cell:
            means.append(cell.cameras["overview"].render(cell.lights).mean())
    assert means[1] > means[0] + 20


@pytest.mark.parametrize("camera", ["overview", "closeup"])
@pytest.mark.parametrize("renderer", ["tiny", "egl"])
def test_camera_projects_points_where_it_renders_them(config, camera, renderer):
    cfg = config(f"cell.cameras.{camera}.renderer={renderer}")
    with Cell(cfg.physics, cfg.cell) as cell:
        cam, hole = cell.cameras[camera], cell.parts["hole"]
        if renderer == "egl" and cam.renderer != p.ER_BULLET_HARDWARE_OPENGL:
            pytest.skip("the EGL renderer plugin does not load on this machine")
        x, y, _ = hole.pose()[0]
        r = hole.spec.extra["radius"] + hole.cfg.wall / 2  # the middle of the block's top face
        ring = [(x + r * math.cos(a), y + r * math.sin(a), hole.top) for a in np.linspace(0, 2 * math.pi, 8, endpoint=False)]
        img = cam.render(cell.lights).astype(int)
        blue = lambda u, v: img[int(v), int(u), 2] > img[int(v), int(u), 0] + 30  # noqa: E731
        assert sum(blue(u, v) for u, v in cam.project(np.array(ring))) >= 7
        (u, v), = cam.project(np.array([[x + 25.0, y, 0.0]]))  # bare table beside the block
        assert not blue(u, v)


def test_reset_is_deterministic(config):
    cfg = config()
    poses = []
    for _ in range(2):
        with Cell(cfg.physics, cfg.cell, seed=5) as cell:
            cell.manipulators["gantry"].move(x=20.0, z=-30.0)
            cell.settle(0.5)
            poses.append(cell.frames())
    assert poses[0] == poses[1]


@pytest.mark.parametrize("override, key", [
    ("cell.parts.hole.kind=washer", "cell.parts.hole.kind"),
    ("cell.parts.hole.segments=2", "cell.parts.hole.segments"),
    ("cell.manipulators.gantry.axes.z.type=linear", "cell.manipulators.gantry.axes.z.type"),
    ("cell.cameras.closeup.encoding=bmp", "cell.cameras.closeup.encoding"),
    ("cell.cameras.closeup.supersample=0", "cell.cameras.closeup.supersample"),
    ("physics.dt=0.5", "physics.dt"),
])
def test_bad_module_config_names_the_key(config, override, key):
    cfg = config(override)
    with pytest.raises(ConfigError) as err:
        Cell(cfg.physics, cfg.cell).close()
    assert str(err.value).startswith(key) and "expected" in str(err.value)


def test_a_supersampled_camera_antialiases_its_edges(config):
    """supersample=3 renders 3x as large and averages each pixel's 9 samples: the same image size and
    mean, edges with intermediate grey levels where a 1x render has only the two sides' levels."""
    levels = {}
    for k in (1, 3):
        cfg = config(f"cell.cameras.closeup.supersample={k}")
        with Cell(cfg.physics, cfg.cell, seed=0) as cell:
            img = cell.cameras["closeup"].render(cell.lights).astype(int)
        assert img.shape == (cfg.cell.cameras.closeup.height, cfg.cell.cameras.closeup.width, 3)
        gray = img.mean(axis=2)
        steps = np.abs(np.diff(gray, axis=1))
        levels[k] = (gray.mean(), np.count_nonzero((steps > 2) & (steps < 0.5 * steps.max())))
    assert levels[3][0] == pytest.approx(levels[1][0], rel=0.03)
    assert levels[3][1] > 1.5 * levels[1][1]  # more partial steps across edges


def test_bad_config_type_names_the_key(config):
    from hydra.errors import ConfigCompositionException

    with pytest.raises(ConfigCompositionException) as err:
        config("cell.cameras.closeup.width=wide")
    cause = str(err.value.__cause__)
    assert "cell.cameras.closeup.width" in cause and "could not be converted to Integer" in cause


def test_unknown_part_field_names_the_key(config):
    cfg = config("+cell.parts.peg.lenght=3")
    with pytest.raises(ConfigError) as err:
        Cell(cfg.physics, cfg.cell).close()
    assert "cell.parts.peg" in str(err.value) and "lenght" in str(err.value)


def test_a_mounted_camera_moves_with_its_link(config):
    cfg = config("cell.cameras.closeup.mount=gantry/x", "cell.cameras.closeup.position=[0,-60,-40]",
                 "cell.cameras.closeup.target=[60,20,-150]", "cell.cameras.closeup.up=[0,1,0]")
    with Cell(cfg.physics, cfg.cell) as cell:
        cam, m = cell.cameras["closeup"], cell.manipulators["gantry"]
        before = np.array(cam.pose()[0])
        hole = np.array([[*cell.parts["hole"].pose()[0][:2], cell.parts["hole"].top]])
        uv_before, img_before = cam.project(hole)[0], cam.render(cell.lights)
        m.move(x=40.0)
        cell.settle(1.0)
        after = np.array(dict((f, pos) for f, pos, _ in cell.frames())["camera/closeup"])
        assert after - before == pytest.approx([40.0, 0.0, 0.0], abs=0.01)
        assert cam.project(hole)[0][0] < uv_before[0] - 5  # the scene shifts left in the image
        assert np.abs(cam.render(cell.lights).astype(int) - img_before).mean() > 1


def test_a_camera_mount_must_be_a_link(config):
    cfg = config("cell.cameras.closeup.mount=gantry/elbow")
    with pytest.raises(ConfigError, match="cell.cameras.closeup.mount: got 'gantry/elbow', expected a manipulator link"):
        Cell(cfg.physics, cfg.cell)


def _with_stage(config, *overrides, fixture=None):
    """The default cell plus an upright x-y stage whose sensor plate faces up (and a fixture)."""
    from omegaconf import OmegaConf, open_dict

    from workbench.config import AxisConfig, FixtureConfig, FTSensorConfig, ManipulatorConfig

    cfg = config(*overrides)
    stage = ManipulatorConfig(base=[-120.0, 100.0, 10.0], base_rpy=[180.0, 0.0, 0.0],
                              axes={"x": AxisConfig(axis=[1, 0, 0], size=[40, 40, 10]),
                                    "y": AxisConfig(axis=[0, 1, 0], size=[40, 40, 10])},
                              ft_sensor=FTSensorConfig(name="plate", flange_size=[50.0, 50.0, 6.0]))
    with open_dict(cfg):
        cfg.cell.manipulators["stage"] = OmegaConf.structured(stage)
        if fixture is not None:
            cfg.cell.fixtures["clamp"] = OmegaConf.structured(FixtureConfig(**fixture))
    return cfg


def test_an_upright_stage_carries_its_plate_on_top_and_weighs_it(config):
    cfg = _with_stage(config)
    with Cell(cfg.physics, cfg.cell) as cell:
        m = cell.manipulators["stage"]
        m.move(x=10.0, y=5.0)
        cell.settle(1.0)
        plate = dict((f, pos) for f, pos, _ in cell.frames())["stage/palm"]
        # flipped: the plate sits above the base, and axis y runs along world -y
        assert plate[2] == pytest.approx(10.0 + (10 + 6) / 2, abs=0.01)
        assert (plate[0], plate[1]) == pytest.approx((-110.0, 95.0), abs=0.01)
        flange_mass = p.getDynamicsInfo(m.body, m.palm_link, physicsClientId=cell.client)[0]
        # the sensor frame turns with the base: its z points down, so the plate weighs +m g on it
        assert m.sensor.raw[2] == pytest.approx(flange_mass * GRAVITY, rel=1e-3)


def test_a_fixture_on_a_stage_clamps_a_part_and_moves_it(config):
    cfg = _with_stage(config, fixture={"link": "stage/palm", "parts": ["peg"]})
    with Cell(cfg.physics, cfg.cell) as cell:
        peg, clamp, stage = cell.parts["peg"], cell.fixtures["clamp"], cell.manipulators["stage"]
        plate_top = 10.0 + 10 / 2 + 6.0
        p.resetBasePositionAndOrientation(peg.body, (-120.0, 100.0, plate_top + 20.0), (0, 0, 0, 1),
                                          physicsClientId=cell.client)
        cell.settle(0.3)
        assert clamp.clamp() == ["peg"] and cell.io()["clamp"] == {"closed": True, "holding": "peg"}
        start = np.array(peg.pose()[0])
        stage.move(x=30.0)
        cell.settle(1.5)
        assert np.array(peg.pose()[0]) - start == pytest.approx([30.0, 0.0, 0.0], abs=0.02)

        def touching():
            return bool(p.getContactPoints(stage.body, peg.body, linkIndexA=clamp.link, physicsClientId=cell.client))
        assert not touching()  # clamped: one rigid assembly, the weld carries the part
        clamp.release()
        cell.settle(0.1)
        assert cell.io()["clamp"]["closed"] is False and touching()  # released: it rests on the plate again
        assert np.array(peg.pose()[0]) - start == pytest.approx([30.0, 0.0, 0.0], abs=0.02)


def test_a_fixture_must_sit_on_a_link_and_name_known_parts(config):
    with pytest.raises(ConfigError, match="cell.fixtures.clamp.link: got 'stage/elbow', expected table or"):
        Cell(**_cell_args(_with_stage(config, fixture={"link": "stage/elbow", "parts": ["peg"]})))
    with pytest.raises(ConfigError, match=r"cell.fixtures.clamp.parts: got \['gear'\]"):
        Cell(**_cell_args(_with_stage(config, fixture={"link": "table", "parts": ["gear"]})))


def _cell_args(cfg):
    return {"physics": cfg.physics, "cell": cfg.cell}


# --- the modular cell (cell=modular; seed 000) ---

@pytest.fixture(scope="module")
def modular_cell(config):
    cfg = config("cell=modular", "demo=amp")
    with Cell(cfg.physics, cfg.cell, seed=0) as c:
        c.settle(0.2)
        yield c


def test_parts_rest_on_their_support(modular_cell):
    tray, target, basal = (modular_cell.parts[n] for n in ("tray", "target", "basal"))
    assert target.pose()[0][2] - target.spec.extra["bottom_offset"] == pytest.approx(tray.top, abs=1e-3)
    plate = modular_cell.parts["basal"].support()
    # a part's frame is its centre of mass, bottom_offset above its bottom
    assert basal.pose()[0][2] - basal.spec.extra["bottom_offset"] == pytest.approx(plate[2], abs=2e-3)
    assert basal.pose()[0][:2] == pytest.approx(plate[:2], abs=1e-3)


def test_an_unknown_support_names_what_was_expected(config):
    cfg = config("cell=modular", "cell.parts.target.support=shelf")
    with pytest.raises(ConfigError, match=r"cell.parts.target.support: got 'shelf', expected '' \(the table\), "
                                          r"a part listed before it \(tray, column\) or a manipulator link"):
        Cell(cfg.physics, cfg.cell)


def _blob(image: np.ndarray, threshold: float = 40.0) -> np.ndarray:
    ys, xs = np.nonzero(image.mean(axis=2) > threshold)
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5])


def test_a_camera_sees_only_its_own_lights(modular_cell):
    cam = modular_cell.cameras["cam_lower"]
    assert modular_cell.lights["lower"].intensity == 0 and modular_cell.lights["room"].intensity > 0
    assert cam.render(modular_cell.lights).max() == 0  # its light is off: black, though the room is lit
    modular_cell.lights["lower"].set(1.0)
    try:
        assert cam.render(modular_cell.lights).mean() > 20
    finally:
        modular_cell.lights["lower"].set(0.0)


def test_a_mirrored_camera_projects_where_it_renders(config):
    for mirror in (False, True):
        cfg = config("cell=modular", f"cell.cameras.tray.mirror={str(mirror).lower()}",
                     "cell.parts.target.position=[30.0,15.0]", "cell.parts.target.color=[1.0,1.0,1.0,1.0]",
                     "cell.parts.tray.color=[0.0,0.0,0.0,1.0]")
        with Cell(cfg.physics, cfg.cell, seed=0) as c:
            target = c.parts["target"]
            uv = c.cameras["tray"].project(np.array([[*target.pose()[0][:2], target.top]]))[0]
            blob = _blob(c.cameras["tray"].render(c.lights), threshold=200)
            assert blob == pytest.approx(uv, abs=1.0), mirror
            assert (uv[0] < 160) == mirror  # +x in the world is left in the mirrored image


def test_a_ring_with_a_bottom_chamfer_goes_down_over_a_shaft(config):
    """The closed loop's 10 µm clearance gear-piece, set on its gear-shaft's axis, slides all the way
    down (the hulls' margins are compensated: the fit is as free as drawn); 20 µm off the axis its
    bottom chamfer takes it on too."""
    from workbench.experiments.amp_hmm.demo import AmpDemo

    cfg = config("experiment=amp_hmm", "amp.order=[gear]")  # the closed loop's gear-piece and gear-shaft
    with Cell(cfg.physics, AmpDemo.cell_config(cfg, 0), seed=0) as c:
        ring, shaft = c.parts["target"], c.parts["basal"]
        assert ring.spec.extra["outer_radius"] == pytest.approx(3.5 + 0.005 + 4.0, abs=1e-6)
        c.fixtures["fixture"].clamp()
        import pybullet as p

        x, y, _ = shaft.pose()[0]
        for offset in (0.0, 0.02):
            p.resetBasePositionAndOrientation(ring.body, (x + offset, y, shaft.top + 0.2), (0, 0, 0, 1),
                                              physicsClientId=c.client)
            p.resetBaseVelocity(ring.body, (0, 0, 0), (0, 0, 0), physicsClientId=c.client)
            for _ in range(300):  # pushed down gently from above: down within 100 steps, then it stays
                p.applyExternalForce(ring.body, -1, (0, 0, -300.0), ring.pose()[0], p.WORLD_FRAME,
                                     physicsClientId=c.client)
                c.step()
            (rx, ry, rz), _ = ring.pose()
            assert rz - ring.spec.extra["bottom_offset"] == pytest.approx(shaft.support()[2], abs=0.05), offset  # down
            assert np.hypot(rx - x, ry - y) < 0.01


# --- the precision cell (experiment=precision_align; seed 001) ---

@pytest.fixture(scope="module")
def precision_cell(config):
    cfg = config("experiment=precision_align")
    with Cell(cfg.physics, cfg.cell, seed=0) as c:
        c.settle(0.5)
        yield c


def test_precision_cell_modules(precision_cell):
    m3 = precision_cell.manipulators["m3"]
    q, _ = m3.joint_positions()
    assert abs(q[0]) < 2e-3  # the standing lift holds its load (gravity feed-forward of a turned base)
    weight = (0.1 + precision_cell.parts["cavity"].spec.mass) * 9810  # flange + cavity, mN
    assert abs(np.linalg.norm(m3.sensor.filtered[:3]) - weight) < 5.0
    io = precision_cell.io()
    assert io["gripper1"]["holding"] == "sleeve" and io["gripper2"]["holding"] == "needle"
    assert io["holder"]["holding"] == "cavity" and io["glue"] == {"on": False, "volume_nl": 0.0}
    sleeve, cavity = precision_cell.parts["sleeve"], precision_cell.parts["cavity"]
    assert abs(sleeve.pose()[0][0] - cavity.pose()[0][0]) < 0.01  # the sleeve hangs above the cavity
    assert cavity.spec.extra["radius"] == 1.35 and len(cavity.spec.shapes) == 2  # chamfer frustum + cylinder


def test_dispenser_counts_the_volume(precision_cell):
    glue = precision_cell.dispensers["glue"]
    glue.on = True
    precision_cell.settle(0.5)
    glue.on = False
    precision_cell.settle(0.1)
    assert precision_cell.io()["glue"]["volume_nl"] == pytest.approx(0.5 * glue.cfg.rate, rel=1e-6)


def _sharpness(image) -> float:
    gray = image.mean(axis=2)
    return float(np.abs(np.diff(gray, axis=1)).max())


def test_depth_of_field_blurs_out_of_focus(precision_cell):
    side = precision_cell.cameras["side"]
    sharp = side.render(precision_cell.lights)
    focus = precision_cell.manipulators["focus_side"]
    focus.move(f=-2.0)  # the microscope 2 mm back: the objects 2 mm outside its focus
    precision_cell.settle(1.5)
    blurred = side.render(precision_cell.lights)
    focus.move(f=0.0)
    precision_cell.settle(1.5)
    assert _sharpness(blurred) < 0.5 * _sharpness(sharp)


def test_defocus_blurs_only_each_levels_box_as_a_whole_image_blur_would(precision_cell):
    side = precision_cell.cameras["side"]
    cfg, rng = side.cfg, np.random.default_rng(3)
    img = rng.integers(0, 256, (side.height, side.width, 3), dtype=np.uint8)
    distance = np.full((side.height, side.width), cfg.focus_distance)  # in focus, but for three patches
    distance[10:60, 200:300] += 1.0  # 1.6 px of sigma: level 2 px
    distance[150:240, 0:40] -= 3.0  # at the image's edges: level 4 px
    distance[100:120, 100:110] += 4.5  # level 8 px, its reach beyond the patch
    depth = (cfg.far - cfg.far * cfg.near / distance) / (cfg.far - cfg.near)  # the depth buffer of those distances
    sigma = cfg.blur_per_mm * np.maximum(0.0, np.abs(distance - cfg.focus_distance) - cfg.depth_of_field / 2)
    levels = np.asarray(side.BLUR_LEVELS)
    nearest = np.abs(sigma[..., None] - levels).argmin(axis=-1)
    expected = img.copy()
    for i in np.unique(nearest):
        if levels[i] > 0:
            whole = cv2.GaussianBlur(img, (0, 0), float(levels[i]))
            expected[nearest == i] = whole[nearest == i]
    assert set(levels[np.unique(nearest)]) == {0.0, 2.0, 4.0, 8.0}
    assert np.array_equal(side._defocus(img, depth.astype(np.float32)), expected)


def test_a_window_is_the_whole_images_region(precision_cell):
    """A region-of-interest readout (``render(window=...)``) gives the whole image's pixels there:
    in focus and with the microscope 1 mm out of focus (each pixel then blurred from neighbours
    outside the window), in the middle and at the image's edges; the renderer's rounding differs in
    at most 1 gray level on a few edge pixels."""
    side, focus = precision_cell.cameras["side"], precision_cell.manipulators["focus_side"]
    windows = [(100, 60, 260, 200), (0, 0, 64, 48), (250, 190, 320, 240), (0, 0, 320, 240)]
    for f in (0.0, -1.0):
        focus.move(f=f)
        precision_cell.settle(1.0)
        whole = side.render(precision_cell.lights).astype(int)
        for u0, v0, u1, v1 in windows:
            window = side.render(precision_cell.lights, window=(u0, v0, u1, v1)).astype(int)
            diff = np.abs(window - whole[v0:v1, u0:u1])
            assert window.shape == (v1 - v0, u1 - u0, 3) and diff.max() <= 1, (f, (u0, v0, u1, v1), diff.max())
            assert (diff.max(axis=2) > 0).mean() < 0.002, (f, (u0, v0, u1, v1))
    focus.move(f=0.0)
    precision_cell.settle(1.0)
    with pytest.raises(ValueError, match="window"):
        side.render(precision_cell.lights, window=(300, 0, 340, 10))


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


def test_bad_rigid_holds_name_the_key(config):
    """hold: grip | rigid; rigid only in a manipulator's gripper or on its palm; never in a fixture."""
    cases = [(("+cell.parts.sleeve.hold=glued",), "cell.parts.sleeve.hold", "expected grip or rigid"),
             (("+cell.parts.backlight_side.hold=rigid",), "cell.parts.backlight_side.hold", "held_by a manipulator"),
             (("+cell.parts.cavity.hold=rigid",), "cell.fixtures.holder.parts", "a fixture clamps loose parts only")]
    for overrides, key, why in cases:
        cfg = config("experiment=precision_align", *overrides)
        with pytest.raises(ConfigError, match=key) as err:
            Cell(cfg.physics, cfg.cell)
        assert why in str(err.value), err.value


def test_a_rigid_part_moves_with_its_manipulator_and_stays_when_the_gripper_opens(config):
    cfg = config("experiment=insertion_stiffness")
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        sleeve, m1 = cell.parts["sleeve"], cell.manipulators["m1"]
        assert "sleeve" not in [frame for frame, _, _ in m1.link_poses()]  # on /tf once, as the part
        assert [frame for frame, _, _ in cell.frames()].count("sleeve") == 1
        before = np.array(sleeve.pose()[0])
        m1.move(x=0.2)
        m1.gripper.open()
        cell.settle(1.0)
        np.testing.assert_allclose(np.array(sleeve.pose()[0]) - before, [0.2, 0.0, 0.0], atol=2e-3)
        assert cell.io()["gripper1"]["holding"] == "sleeve"
        with pytest.raises(ValueError, match="held rigidly"):
            sleeve.place([0.0, 0.0], 0.0)
