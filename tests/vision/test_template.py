"""Template matching (workbench.vision.template) on real PyBullet renders: a flat box-shaped part
on the table under a camera looking straight down; the simulator's poses are the ground truth."""

from __future__ import annotations


import numpy as np
import pytest
from omegaconf import OmegaConf

from workbench.cell import Cell
from workbench.config import CellConfig
from workbench.vision.template import Template, find, pixel_to_plane, plane_homography, pose_error, tray_pose

LIGHTS = {"key": {"direction": [0.4, -0.6, 1.0], "intensity": 0.8},
          "fill": {"direction": [-0.6, 0.3, 0.8], "intensity": 0.4}}
HEIGHT = 250.0  # mm, camera above the table: 0.46 mm/px at 240 px, fov 25 deg


def looking(position, target, up=(0, 1, 0), size=240, fov=25.0) -> dict:
    return {"width": size, "height": size, "fov_y": fov, "position": list(position), "target": list(target),
            "up": list(up), "encoding": "png"}


def plate(position=(0.0, 0.0), half=8.0, thickness=2.0, color=(0.85, 0.55, 0.2, 1.0), mass=0.02) -> dict:
    """A box-shaped peg lying flat: thin, so its side walls barely show in perspective."""
    return {"kind": "peg", "shape": "box", "radius": half, "length": thickness, "mass": mass,
            "position": list(position), "color": list(color)}


def vision_cell(physics, cameras: dict, parts: dict) -> Cell:
    cell = OmegaConf.merge(OmegaConf.structured(CellConfig),
                           {"name": "vision", "table_size": [300, 300, 10], "cameras": cameras,
                            "lights": LIGHTS, "parts": parts})
    return Cell(physics, cell, seed=0)


def tray_cell(physics) -> Cell:
    """A flat part under a downward camera ("top"), and an oblique camera for the geometry."""
    return vision_cell(physics, {"top": looking((0, 0, HEIGHT), (0, 0, 0)),
                                 "oblique": looking((60, -70, 90), (60, 20, 15), up=(0, 0, 1))},
                       {"part": plate()})


def scale_lights(cell: Cell, factor: float) -> None:
    for name, light in cell.lights.items():
        light.set(LIGHTS[name]["intensity"] * factor)


@pytest.fixture(scope="module")
def physics(config):
    return config().physics


@pytest.fixture(scope="module")
def tray(physics):
    """The cell and a template taught at the part's rest pose (0, 0), yaw 0."""
    cell = tray_cell(physics)
    cam, part = cell.cameras["top"], cell.parts["part"]
    uv = cam.project(np.array([[0.0, 0.0, part.top]]))[0]
    template = Template.cut(cam.render(cell.lights), uv, 48, name="part")
    yield cell, template
    cell.close()


def truth(cell: Cell, name="part", camera="top"):
    """(u, v) of the part's top centre, its (x, y) mm and yaw deg, from the simulator."""
    part = cell.parts[name]
    (x, y, _), _ = part.pose()
    return cell.cameras[camera].project(np.array([[x, y, part.top]]))[0], (x, y), part.yaw()


def test_find_and_tray_pose_match_the_simulator_to_a_fraction_of_a_pixel_and_a_degree(tray):
    cell, template = tray
    cam, part = cell.cameras["top"], cell.parts["part"]
    rng = np.random.default_rng(0)
    px, mm, deg = [], [], []
    for _ in range(12):
        part.place(rng.uniform(-25, 25, 2), rng.uniform(-40, 40))
        cell.reset_clock()
        uv, xy, yaw = truth(cell)
        image = cam.render(cell.lights)
        pose = tray_pose(image, template, cam.K, cam.world_to_cam, part.top)
        px.append((pose["u"] - uv[0], pose["v"] - uv[1]))
        mm.append((pose["x_mm"] - xy[0], pose["y_mm"] - xy[1]))
        deg.append(pose["yaw_deg"] - yaw)
        assert pose["score"] > 0.85
        assert pose["angle_deg"] == pytest.approx(pose["yaw_deg"], abs=1e-6)  # image up = world +y: same sign
    px, mm, deg = np.abs(px), np.abs(mm), np.abs(deg)
    # measured over these 12 poses: px max 0.66, rms 0.29; mm max 0.30; deg max 0.28, rms 0.17
    assert px.max() < 0.8 and np.sqrt((px ** 2).mean()) < 0.4
    assert mm.max() < 0.4
    assert deg.max() < 1.0 and np.sqrt((deg ** 2).mean()) < 0.45


def test_coarse_to_fine_finds_what_the_exhaustive_scan_finds(tray):
    cell, template = tray
    cam, part = cell.cameras["top"], cell.parts["part"]
    for xy, yaw in [((12.0, -7.0), 31.0), ((-20.0, 15.0), -43.5)]:
        part.place(xy, yaw)
        cell.reset_clock()
        image = cam.render(cell.lights)
        fast, full = find(image, template), find(image, template, coarse_to_fine=False)
        assert (fast.u, fast.v, fast.angle_deg, fast.score) == pytest.approx(
            (full.u, full.v, full.angle_deg, full.score), abs=1e-5)


def test_the_match_does_not_move_with_the_light_level(tray):
    cell, template = tray
    cam, part = cell.cameras["top"], cell.parts["part"]
    part.place((9.0, -14.0), 17.0)
    cell.reset_clock()
    images = {}
    for factor in (1.0, 0.4):
        scale_lights(cell, factor)
        images[factor] = cam.render(cell.lights)
    scale_lights(cell, 1.0)
    assert images[0.4].mean() < 0.6 * images[1.0].mean()
    bright, dim = find(images[1.0], template), find(images[0.4], template)
    assert dim.score > 0.9
    assert (dim.u, dim.v, dim.angle_deg) == pytest.approx((bright.u, bright.v, bright.angle_deg), abs=0.05)


def test_nothing_is_found_with_the_lights_off(tray):
    cell, template = tray
    cam, part = cell.cameras["top"], cell.parts["part"]
    scale_lights(cell, 0.0)
    try:
        dark = cam.render(cell.lights)
    finally:
        scale_lights(cell, 1.0)
    assert dark.max() == 0
    assert find(dark, template) is None
    assert tray_pose(dark, template, cam.K, cam.world_to_cam, part.top) is None
    assert pose_error(dark, dark, template, template, mm_per_px=0.5) is None


@pytest.mark.parametrize("camera", ["top", "oblique"])
def test_pixel_to_plane_inverts_the_camera_projection(tray, camera):
    cell, _ = tray
    cam = cell.cameras[camera]
    rng = np.random.default_rng(1)
    points = np.c_[rng.uniform(-30, 90, (20, 2)), np.full(20, 7.5)]
    uv = cam.project(points)
    np.testing.assert_allclose(pixel_to_plane(cam.K, cam.world_to_cam, uv, 7.5), points, atol=1e-9)
    np.testing.assert_allclose(pixel_to_plane(cam.K, cam.world_to_cam, uv[0], 7.5), points[0], atol=1e-9)
    H = plane_homography(cam.K, cam.world_to_cam, 7.5)
    xy = np.c_[uv, np.ones(len(uv))] @ H.T
    np.testing.assert_allclose(xy[:, :2] / xy[:, 2:], points[:, :2], atol=1e-9)
    with pytest.raises(ValueError, match="behind the camera"):
        pixel_to_plane(cam.K, cam.world_to_cam, uv, cam.pose()[0][2] + 10.0)


def test_pose_error_of_a_target_seen_from_below_and_a_basal_part_seen_from_above(physics):
    # target: a static part beside the table, its underside seen by a camera looking up (mirrored);
    # basal: a larger plate on the table, seen from above
    cell = vision_cell(physics, {"upper": looking((-60, 0, HEIGHT), (-60, 0, 0)),
                                 "lower": looking((230, 0, -HEIGHT), (230, 0, 0))},
                       {"target": plate((230.0, 0.0), mass=0.0),
                        "basal": plate((-60.0, 0.0), half=10.0, thickness=4.0, color=(0.35, 0.45, 0.6, 1.0))})
    with cell:
        upper, lower = cell.cameras["upper"], cell.cameras["lower"]
        target, basal = cell.parts["target"], cell.parts["basal"]
        bottom = target.pose()[0][2] - target.spec.extra["bottom_offset"]  # the face the lower camera sees
        t_uv, = lower.project(np.array([[230.0, 0.0, bottom]]))
        b_uv, = upper.project(np.array([[-60.0, 0.0, basal.top]]))
        t_tpl = Template.cut(lower.render(cell.lights), t_uv, 48, "target")
        b_tpl = Template.cut(upper.render(cell.lights), b_uv, 64, "basal")
        maps = dict(mm_per_px=plane_homography(upper.K, upper.world_to_cam, basal.top),
                    target_mm_per_px=plane_homography(lower.K, lower.world_to_cam, bottom))
        for (txy, tyaw), (bxy, byaw) in [(((236.0, 5.0), 12.0), ((-66.0, -4.0), -20.0)),
                                         (((222.0, -9.0), -30.0), ((-51.0, 8.0), 25.0))]:
            target.place(txy, tyaw)
            basal.place(bxy, byaw)
            cell.reset_clock()
            (tx, ty, _), (bx, by, _) = target.pose()[0], basal.pose()[0]
            images = lower.render(cell.lights), upper.render(cell.lights)
            err = pose_error(*images, t_tpl, b_tpl, **maps)
            assert err["dx_mm"] == pytest.approx(bx - tx, abs=0.4)
            assert err["dy_mm"] == pytest.approx(by - ty, abs=0.4)
            assert err["dyaw_deg"] == pytest.approx(basal.yaw() - target.yaw(), abs=1.0)
            assert min(err["target_score"], err["basal_score"]) > 0.8
            # the mirrored lower view turns the target's image rotation the other way
            t_match = find(images[0], t_tpl)
            assert t_match.angle_deg == pytest.approx(-target.yaw(), abs=1.0)
            # a scalar scale: x along +u, y along -v, yaw as displayed
            flat = pose_error(*images, t_tpl, b_tpl, mm_per_px=0.5)
            assert (flat["dx_mm"], flat["dy_mm"]) == pytest.approx((0.5 * flat["du"], -0.5 * flat["dv"]))
            assert flat["dyaw_deg"] == pytest.approx(find(images[1], b_tpl).angle_deg - t_match.angle_deg, abs=1e-6)


def test_a_template_survives_npz_and_png_round_trips(tray, tmp_path):
    cell, template = tray
    image = cell.cameras["top"].render(cell.lights)
    for suffix in (".npz", ".png"):
        loaded = Template.load(template.save(tmp_path / f"part{suffix}"))
        np.testing.assert_array_equal(loaded.pattern, template.pattern)
        np.testing.assert_array_equal(loaded.mask, template.mask)
        assert (loaded.ref, loaded.name, loaded.taught_uv) == (template.ref, template.name, template.taught_uv)
        assert find(image, loaded) == find(image, template)
    assert (tmp_path / "part.json").exists()
    with pytest.raises(ValueError, match="is not 8-bit gray levels .* save it as .npz"):
        Template(template.pattern * 1.5, template.ref).save(tmp_path / "edges.png")
    unmasked = Template.load(Template.cut(image, template.taught_uv, 40, circular=False).save(tmp_path / "u.png"))
    assert unmasked.mask is None


def test_bad_inputs_raise_clear_errors(tray, tmp_path):
    cell, template = tray
    image = cell.cameras["top"].render(cell.lights)
    with pytest.raises(ValueError, match=r"template 'part' \(48x48 px\) is bigger than the image \(40x30 px\)"):
        find(image[:30, :40], template)
    with pytest.raises(ValueError, match="angles: got \\(10.0, -10.0\\), expected a non-empty range"):
        find(image, template, angles=(10, -10))
    with pytest.raises(ValueError, match="step: got 0"):
        find(image, template, step=0)
    with pytest.raises(ValueError, match="min_score"):
        find(image, template, min_score=1.5)
    with pytest.raises(ValueError, match="expected \\(H, W\\) gray or \\(H, W, 3\\) RGB"):
        find(image[:, :, :2], template)
    with pytest.raises(ValueError, match="leaves the 240x240 px image"):
        Template.cut(image, (10.0, 10.0), 48)
    with pytest.raises(ValueError, match="no contrast"):
        Template.cut(image, (30.0, 30.0), 20, name="table")  # bare table
    with pytest.raises(ValueError, match="expected .npz or .png"):
        template.save(tmp_path / "part.pkl")
    with pytest.raises(ValueError, match="mm_per_px: got shape \\(2, 3\\)"):
        pose_error(image, image, template, template, mm_per_px=np.ones((2, 3)))
    with pytest.raises(ValueError, match="world_to_cam: got shape \\(3, 3\\)"):
        pixel_to_plane(cell.cameras["top"].K, np.eye(3), (1.0, 2.0), 0.0)
