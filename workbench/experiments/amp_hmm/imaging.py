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

from workbench.cell.camera import Light
from workbench.config import LightConfig
from workbench.experiments.amp_hmm.errors import InstructionFailed
from workbench.units import wrap_deg
from workbench.vision.template import Template, plane_homography, to_gray
from workbench.vision.template import pose_error as match_pose_error
from workbench.vision.template import tray_pose as match_tray

MIN_SCORE = 0.6  # tray: gray levels
MIN_EDGE_SCORE = 0.4  # CAM: outlines, partly hidden by the gripper's fingers
SEARCH_MARGIN_PX = 30.0  # px (~4.5 mm at the working distance): the parts' placement tolerance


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


def _angles(symmetry: float) -> tuple[float, float]:
    return (0.0, 0.0) if symmetry >= 360 else (-symmetry / 2, symmetry / 2 - 1.0)


def _template(cam, part, image, world_to_cam, face_z: float, name: str, radii: float = 3.2,
              size_radius: float | None = None) -> Template:
    """A square crop of ``radii`` times ``size_radius`` (default: the part's radius; a hole's is its
    bore) around the part's axis on its imaged face."""
    xyz = (world_to_cam @ np.r_[part.pose()[0][:2], face_z, 1.0])[:3]
    uv = (cam.K @ xyz)[:2] / xyz[2]
    radius_px = abs(cam.K[1, 1]) * (size_radius or part.spec.extra["radius"]) / xyz[2]
    h, w = image.shape[:2]
    inside = min(uv[0], uv[1], w - uv[0], h - uv[1])  # the crop must stay in the image
    size = int(min(radii * radius_px, 2 * inside - 2))
    return Template.cut(image, uv, size, name=name)


def teach(executor, target: str, basal: str, measure_z: float) -> None:
    """Teach the tray, target and basal templates with the parts at their nominal poses; the CAM
    ones at the CAM's working distances (the target's bottom at ``measure_z`` mm)."""
    cell, vision = executor.cell, executor.vision
    part, base = cell.parts[target], cell.parts[basal]
    tray = executor.camera("tray")
    vision.templates["tray"] = _template(tray, part, tray.render(cell.lights), tray.world_to_cam, part.top,
                                         f"{target}@tray", size_radius=part.spec.extra["outer_radius"])
    vision.tray_yaw = part.yaw()
    upper, lower = executor.camera("upper"), executor.camera("lower")
    mount_z = upper.mount_pose()[0][2] if upper.mount_pose else 0.0
    # the target, from below, in free space out of every other body's way
    pos, orn = part.pose()
    aloft = np.array([0.0, -1500.0, 500.0])
    p.resetBasePositionAndOrientation(part.body, aloft, orn, physicsClientId=cell.client)
    bottom = aloft[2] - part.spec.extra["bottom_offset"]
    origin = np.r_[aloft[:2], bottom - (measure_z - mount_z)]
    image, w2c = upper.render_from(origin, np.eye(3), _lamp([0.2, 0.3, -1.0]))
    vision.templates["upper"] = _template(upper, part, edges(image), w2c, bottom, f"{target}@upper", radii=2.6,
                                          size_radius=part.spec.extra["outer_radius"])
    p.resetBasePositionAndOrientation(part.body, pos, orn, physicsClientId=cell.client)
    # the basal part, from above, where the CAM will see it
    top = base.top
    image, w2c = lower.render_from(np.r_[base.pose()[0][:2], mount_z], np.eye(3), _lamp([0.2, 0.3, 1.0]))
    vision.templates["lower"] = _template(lower, base, edges(image), w2c, top, f"{basal}@lower")


def tray_pose(executor) -> dict:
    cell, vision = executor.cell, executor.vision
    cam = executor.camera("tray")
    part = cell.parts[executor.target_part]
    found = match_tray(cam.render(cell.lights), vision.templates["tray"], cam.K, cam.world_to_cam, part.top,
                       taught_yaw_deg=vision.tray_yaw, angles=_angles(executor.symmetry), min_score=MIN_SCORE)
    return _result(executor, "part", found, "the part in the tray")


def pose_error(executor) -> dict:
    cell, vision = executor.cell, executor.vision
    upper, lower = executor.camera("upper"), executor.camera("lower")
    target, basal = cell.parts[executor.target_part], cell.parts[executor.basal_part]
    bottom = target.pose()[0][2] - target.spec.extra["bottom_offset"]
    up, low = vision.templates["upper"], vision.templates["lower"]
    found = match_pose_error(_search_region(edges(upper.render(cell.lights)), up),
                             _search_region(edges(lower.render(cell.lights)), low), up, low,
                             plane_homography(lower.K, lower.world_to_cam, basal.top),
                             plane_homography(upper.K, upper.world_to_cam, bottom),
                             angles=_angles(executor.symmetry), min_score=MIN_EDGE_SCORE)
    if found is not None:  # a symmetric part's yaw is only known modulo its symmetry
        found["dyaw_deg"] = wrap_deg(found["dyaw_deg"], executor.symmetry)
    return _result(executor, "error", found, "the target and the basal part in the CAM images")


def _result(executor, slot: str, found: dict | None, what: str) -> dict:
    setattr(executor.vision, slot, found)
    if found is None:
        raise InstructionFailed(f"ImageProcessing found no match of {what} (is its light on?)")
    return {k: round(float(v), 5) for k, v in found.items()}
