"""The ImageProcessing programs of the modular cell, on its rendered camera images.

``tray_pose``: template matching on the tray camera gives the target part's pose on the tray.
``pose_error``: the CAM's upward (mirrored) and downward cameras image the target part and the
basal part on one image plane; matching both gives the basal-minus-target offset and yaw.
Templates are taught once per part before the run (``teach``), as an engineer trains a model.
"""

from __future__ import annotations

import cv2
import numpy as np
import pybullet as p

from ..cell.camera import Light
from ..config import LightConfig
from ..vision.template import Template, plane_homography, pose_error as match_pose_error, to_gray
from ..vision.template import tray_pose as match_tray

TEACH_DISTANCE = 32.0  # mm, the CAM cameras' working distance (the target's bottom, the basal's top)
MIN_SCORE = 0.6  # tray: gray levels
MIN_EDGE_SCORE = 0.4
SEARCH_MARGIN_PX = 30.0  # px (~4.5 mm at the working distance): the parts' placement tolerance  # CAM: outlines, partly hidden by the gripper's fingers


def _lamp(direction) -> dict[str, Light]:
    """A teach-time light at full intensity from the camera's side."""
    return {"teach": Light("teach", LightConfig(direction=list(direction), intensity=1.0))}


def edges(image) -> np.ndarray:
    """Gradient magnitude of the blurred gray image: the CAM matches outlines, whose contrast
    does not flip with what happens to be behind a part (a palm, a finger, the sky)."""
    gray = cv2.GaussianBlur(to_gray(image), (0, 0), 1.0)
    return cv2.magnitude(cv2.Sobel(gray, cv2.CV_32F, 1, 0), cv2.Sobel(gray, cv2.CV_32F, 0, 1))


def _search_region(edge_image: np.ndarray, template: Template, margin_px: float = SEARCH_MARGIN_PX) -> np.ndarray:
    """The CAM's search region: a disc about the image centre (the assembly axis), a template
    plus ``margin_px`` wide; edges outside it (the block's outer rim, other parts) are dropped."""
    h, w = edge_image.shape
    yy, xx = np.mgrid[:h, :w]
    radius = max(template.shape) / 2 + margin_px
    return np.where((xx + 0.5 - w / 2) ** 2 + (yy + 0.5 - h / 2) ** 2 <= radius ** 2, edge_image, 0.0)


def _wrap(deg: float, period: float) -> float:
    return (deg + period / 2) % period - period / 2


def _angles(symmetry: float) -> tuple[float, float]:
    return (0.0, 0.0) if symmetry >= 360 else (-symmetry / 2, symmetry / 2 - 1.0)


def _template(cam, part, image, world_to_cam, face_z: float, name: str, radii: float = 3.2) -> Template:
    """A square crop of ``radii`` part radii around the part's axis on its imaged face."""
    xyz = (world_to_cam @ np.r_[part.pose()[0][:2], face_z, 1.0])[:3]
    uv = (cam.K @ xyz)[:2] / xyz[2]
    radius_px = abs(cam.K[1, 1]) * part.spec.extra["radius"] / xyz[2]
    h, w = image.shape[:2]
    inside = min(uv[0], uv[1], w - uv[0], h - uv[1])  # the crop must stay in the image
    size = int(min(radii * radius_px, 2 * inside - 2))
    return Template.cut(image, uv, size, name=name)


def teach(executor, target: str, basal: str) -> None:
    """Teach the tray, target and basal templates with the parts at their nominal poses."""
    cell, vision = executor.cell, executor.vision
    amp = cell.cfg.amp
    part, base = cell.parts[target], cell.parts[basal]
    tray = executor._camera("tray")
    image = tray.render(cell.lights)
    vision.templates["tray"] = _template(tray, part, image, tray.world_to_cam, part.top, f"{target}@tray")
    vision.tray_yaw = part.yaw()
    # the CAM cameras, away from their mount: below the target in free space, above the basal part
    upper, lower = (cell.cameras[amp.cameras[r]] for r in ("upper", "lower"))
    pos, orn = part.pose()
    aloft = np.array([0.0, -1500.0, 500.0])  # out of every other body's way
    p.resetBasePositionAndOrientation(part.body, aloft, orn, physicsClientId=cell.client)
    bottom = aloft[2] - part.spec.extra["bottom_offset"]
    image, w2c = upper.render_from(aloft - [0, 0, part.spec.extra["bottom_offset"] + TEACH_DISTANCE + 3.0],
                                   np.eye(3), _lamp([0.2, 0.3, -1.0]))
    vision.templates["upper"] = _template(upper, part, edges(image), w2c, bottom, f"{target}@upper", radii=2.6)
    p.resetBasePositionAndOrientation(part.body, pos, orn, physicsClientId=cell.client)
    top = base.top
    image, w2c = lower.render_from(np.r_[base.pose()[0][:2], top + TEACH_DISTANCE + 3.0], np.eye(3),
                                   _lamp([0.2, 0.3, 1.0]))
    vision.templates["lower"] = _template(lower, base, edges(image), w2c, top, f"{basal}@lower")
    vision.basal_yaw = base.yaw()


def tray_pose(executor) -> dict:
    cell, vision = executor.cell, executor.vision
    cam = executor._camera("tray")
    part = cell.parts[executor.target_part]
    found = match_tray(cam.render(cell.lights), vision.templates["tray"], cam.K, cam.world_to_cam, part.top,
                       taught_yaw_deg=vision.tray_yaw, angles=_angles(executor.symmetry), min_score=MIN_SCORE)
    return _result(executor, "part", found, "the part in the tray")


def pose_error(executor) -> dict:
    cell, vision = executor.cell, executor.vision
    upper, lower = executor._camera("upper"), executor._camera("lower")
    target, basal = cell.parts[executor.target_part], cell.parts[executor.basal_part]
    bottom = target.pose()[0][2] - target.spec.extra["bottom_offset"]
    up, low = vision.templates["upper"], vision.templates["lower"]
    found = match_pose_error(_search_region(edges(upper.render(cell.lights)), up),
                             _search_region(edges(lower.render(cell.lights)), low), up, low,
                             plane_homography(lower.K, lower.world_to_cam, basal.top),
                             plane_homography(upper.K, upper.world_to_cam, bottom),
                             angles=_angles(executor.symmetry), min_score=MIN_EDGE_SCORE)
    if found is not None:  # a symmetric part's yaw is only known modulo its symmetry
        found["dyaw_deg"] = _wrap(found["dyaw_deg"], executor.symmetry)
    return _result(executor, "error", found, "the target and the basal part in the CAM images")


def _result(executor, slot: str, found: dict | None, what: str) -> dict:
    from .executor import InstructionFailed

    setattr(executor.vision, slot, found)
    if found is None:
        raise InstructionFailed(f"ImageProcessing found no match of {what} (is its light on?)")
    return {k: round(float(v), 5) for k, v in found.items()}
