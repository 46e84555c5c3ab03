"""The modular cell's building blocks: supports, camera lighting and mirroring, ring fits."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.cell import Cell
from workbench.errors import ConfigError


@pytest.fixture(scope="module")
def cell(config):
    cfg = config("cell=modular", "demo=amp")
    with Cell(cfg.physics, cfg.cell, seed=0) as c:
        c.settle(0.2)
        yield c


def test_parts_rest_on_their_support(cell):
    tray, target, basal = (cell.parts[n] for n in ("tray", "target", "basal"))
    assert target.pose()[0][2] - target.spec.extra["bottom_offset"] == pytest.approx(tray.top, abs=1e-3)
    plate = cell.parts["basal"].support()
    assert basal.pose()[0][2] == pytest.approx(plate[2], abs=2e-3)  # a hole's frame is its bottom
    assert basal.pose()[0][:2] == pytest.approx(plate[:2], abs=1e-3)


def test_an_unknown_support_names_what_was_expected(config):
    cfg = config("cell=modular", "cell.parts.target.support=shelf")
    with pytest.raises(ConfigError, match=r"cell.parts.target.support: got 'shelf', expected '' \(the table\), "
                                          r"a part listed before it \(tray, column\) or a manipulator link"):
        Cell(cfg.physics, cfg.cell)


def _blob(image: np.ndarray, threshold: float = 40.0) -> np.ndarray:
    ys, xs = np.nonzero(image.mean(axis=2) > threshold)
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5])


def test_a_camera_sees_only_its_own_lights(cell):
    cam = cell.cameras["cam_lower"]
    assert cell.lights["lower"].intensity == 0 and cell.lights["room"].intensity > 0
    assert cam.render(cell.lights).max() == 0  # its light is off: black, though the room is lit
    cell.lights["lower"].set(1.0)
    try:
        assert cam.render(cell.lights).mean() > 20
    finally:
        cell.lights["lower"].set(0.0)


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
    from workbench.demo.amp_demo import AmpDemo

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
            for _ in range(1500):  # pushed down gently from above
                p.applyExternalForce(ring.body, -1, (0, 0, -300.0), ring.pose()[0], p.WORLD_FRAME,
                                     physicsClientId=c.client)
                c.step()
            (rx, ry, rz), _ = ring.pose()
            assert rz == pytest.approx(shaft.support()[2], abs=0.05), offset  # down on the plate
            assert np.hypot(rx - x, ry - y) < 0.01
