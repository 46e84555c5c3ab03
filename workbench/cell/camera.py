"""Pinhole cameras rendered by PyBullet, and the light sources that shade their images."""

from __future__ import annotations

import math
import pkgutil

import cv2
import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from workbench.errors import ConfigError


def load_egl(client: int) -> bool:
    """Load PyBullet's EGL renderer plugin into a client (before any body exists, or it draws
    none); False where it cannot run."""
    loader = pkgutil.get_loader("eglRenderer")
    return loader is not None and p.loadPlugin(loader.get_filename(), "_eglRendererPlugin",
                                               physicsClientId=client) >= 0


class Camera:
    """Intrinsics from the vertical field of view, extrinsics from position/target/up (mm), given
    in the world or, for a camera ``mount``ed on a moving link, in that link's frame: ``mount_pose``
    then returns the link's world pose (position, quaternion xyzw) and the camera follows it."""

    def __init__(self, client: int, name: str, cfg, rng: np.random.Generator, mount_pose=None,
                 egl: bool = False):
        key = f"cell.cameras.{name}"
        if cfg.encoding not in ("jpeg", "png"):
            raise ConfigError(f"{key}.encoding", f"got {cfg.encoding!r}, expected jpeg or png")
        if cfg.renderer not in ("tiny", "egl"):
            raise ConfigError(f"{key}.renderer", f"got {cfg.renderer!r}, expected tiny or egl")
        if cfg.width <= 0 or cfg.height <= 0:
            raise ConfigError(f"{key}.width", "expected a positive image size")
        if cfg.supersample < 1:
            raise ConfigError(f"{key}.supersample", f"got {cfg.supersample}, expected an integer >= 1")
        self.client, self.name, self.cfg, self.rng = client, name, cfg, rng
        self.width, self.height = cfg.width, cfg.height
        fy = cfg.height / 2 / math.tan(math.radians(cfg.fov_y) / 2)
        self.K = np.array([[fy, 0, cfg.width / 2], [0, fy, cfg.height / 2], [0, 0, 1]])
        if cfg.mirror:  # u -> width - u
            self.K[0, 0] = -fy
        self.proj = p.computeProjectionMatrixFOV(cfg.fov_y, cfg.width / cfg.height, cfg.near, cfg.far,
                                                 physicsClientId=client)
        self.renderer = p.ER_TINY_RENDERER
        if cfg.renderer == "egl" and egl:
            self.renderer = p.ER_BULLET_HARDWARE_OPENGL
        self.mount_pose = mount_pose
        self._mounted_at = None
        self._place(np.zeros(3), np.eye(3))

    def _place(self, origin: np.ndarray, rot: np.ndarray) -> None:
        """Extrinsics from the config's position/target/up, taken in a frame at (origin, rot)."""
        cfg = self.cfg
        eye, target = (origin + rot @ np.asarray(v, float) for v in (cfg.position, cfg.target))
        up = rot @ np.asarray(cfg.up, float)
        self.view = p.computeViewMatrix(eye.tolist(), target.tolist(), up.tolist(), physicsClientId=self.client)
        # world -> camera (OpenCV: x right, y down, z forward), from the OpenGL view matrix
        gl = np.array(self.view).reshape(4, 4).T
        self.world_to_cam = np.diag([1.0, -1.0, -1.0, 1.0]) @ gl
        cam_to_world = np.linalg.inv(self.world_to_cam)
        self._pose = (cam_to_world[:3, 3].copy(), Rotation.from_matrix(cam_to_world[:3, :3]).as_quat())

    def _follow(self) -> None:
        if self.mount_pose is None:
            return
        pos, orn = self.mount_pose()
        if (pos, orn) != self._mounted_at:
            self._mounted_at = (pos, orn)
            self._place(np.asarray(pos, float), Rotation.from_quat(orn).as_matrix())

    def render_from(self, origin, rot, lights: dict[str, "Light"]) -> tuple[np.ndarray, np.ndarray]:
        """An image as if the camera's mount were at (origin mm, rot 3x3), and the world-to-camera
        matrix it was taken with (for teaching templates away from the working pose)."""
        self._place(np.asarray(origin, float), np.asarray(rot, float))
        saved, self.mount_pose = self.mount_pose, None
        try:
            return self.render(lights, own_lights=False), self.world_to_cam.copy()
        finally:
            self.mount_pose, self._mounted_at = saved, None
            self._place(np.zeros(3), np.eye(3))

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Camera optical frame (x right, y down, z forward) in the world: position (mm), xyzw."""
        self._follow()
        return self._pose

    def project(self, points_mm: np.ndarray) -> np.ndarray:
        """Pixel coordinates (n, 2) of world points (n, 3)."""
        self._follow()
        pts = np.c_[np.asarray(points_mm, float), np.ones(len(points_mm))] @ self.world_to_cam.T
        uv = pts[:, :3] @ self.K.T
        return uv[:, :2] / uv[:, 2:3]

    def render(self, lights: dict[str, "Light"], own_lights: bool = True, window=None) -> np.ndarray:
        """An RGB image (H, W, 3) uint8 lit by the cell's lights: those of ``cfg.lights`` if given
        (and ``own_lights``), else all of ``lights``. ``window`` (u0, v0, u1, v1) px: only that
        region of the image, as a camera's region-of-interest readout (an off-axis frustum of the
        same optics, defocused with the neighbours its blur reaches): the same pixels as the whole
        image's, up to the renderer's rounding (tests/cell/test_cell.py); the noise is the window's own."""
        self._follow()
        if self.cfg.lights and own_lights:
            lights = {name: lights[name] for name in self.cfg.lights}
        u0, v0, u1, v1 = self._check_window(window)
        shading = combine_lights(lights)
        if shading["lightDiffuseCoeff"] + shading["lightAmbientCoeff"] == 0:  # no light: a black image
            return np.zeros((v1 - v0, u1 - u0, 3), np.uint8)
        if self.cfg.mirror:  # rendered unmirrored, flipped at the end
            u0, u1 = self.width - u1, self.width - u0
        defocus = self.cfg.focus_distance > 0 and self.cfg.blur_per_mm > 0
        pad = self.BLUR_REACH if defocus and window is not None else 0
        box = (max(0, u0 - pad), max(0, v0 - pad), min(self.width, u1 + pad), min(self.height, v1 + pad))
        img, depth = self._rendered(box, shading)
        if defocus:
            img = self._defocus(img, depth)
        img = img[v0 - box[1]:v1 - box[1], u0 - box[0]:u1 - box[0]]
        if self.renderer != p.ER_TINY_RENDERER:  # the OpenGL path ignores light parameters
            img = np.clip(img * min(1.0, shading["lightDiffuseCoeff"] + shading["lightAmbientCoeff"]), 0, 255)
        if self.cfg.mirror:
            img = img[:, ::-1]
        if self.cfg.noise_std > 0:
            img = img + self.rng.normal(0.0, self.cfg.noise_std, img.shape)
        return np.clip(img, 0, 255).astype(np.uint8)

    def _check_window(self, window) -> tuple[int, int, int, int]:
        if window is None:
            return 0, 0, self.width, self.height
        u0, v0, u1, v1 = (int(x) for x in window)
        if not (0 <= u0 < u1 <= self.width and 0 <= v0 < v1 <= self.height):
            raise ValueError(f"camera {self.name}: window {tuple(window)} is not inside its "
                             f"{self.width} x {self.height} image (u0 < u1 <= width, v0 < v1 <= height)")
        return u0, v0, u1, v1

    def _rendered(self, box, shading) -> tuple[np.ndarray, np.ndarray]:
        """Colour and depth buffer of the unmirrored image's region ``box`` (u0, v0, u1, v1), each
        pixel the mean of its supersample x supersample samples."""
        u0, v0, u1, v1 = box
        proj = self.proj
        if box != (0, 0, self.width, self.height):  # the full frustum's slice through those pixels
            top = self.cfg.near * math.tan(math.radians(self.cfg.fov_y) / 2)
            right = top * self.width / self.height
            proj = p.computeProjectionMatrix(right * (2 * u0 / self.width - 1), right * (2 * u1 / self.width - 1),
                                             top * (1 - 2 * v1 / self.height), top * (1 - 2 * v0 / self.height),
                                             self.cfg.near, self.cfg.far, physicsClientId=self.client)
        k, w, h = self.cfg.supersample, u1 - u0, v1 - v0
        _, _, rgba, depth, _ = p.getCameraImage(k * w, k * h, self.view, proj, renderer=self.renderer, shadow=0,
                                                **shading, physicsClientId=self.client)
        img = np.asarray(rgba, dtype=np.uint8).reshape(k * h, k * w, 4)[:, :, :3]
        depth = np.asarray(depth, np.float32).reshape(k * h, k * w)
        if k > 1:
            img = cv2.resize(img, (w, h), interpolation=cv2.INTER_AREA)
            depth = cv2.resize(depth, (w, h), interpolation=cv2.INTER_AREA)
        return img, depth

    BLUR_LEVELS = (0.0, 0.5, 1.0, 2.0, 4.0, 8.0)  # px of sigma; a pixel takes the nearest level
    BLUR_REACH = int(np.ceil(4 * BLUR_LEVELS[-1])) + 1  # px: how far the widest blur reaches

    def _defocus(self, img: np.ndarray, depth_buffer: np.ndarray) -> np.ndarray:
        """Depth of field: blur each pixel by how far its surface lies outside the sharp zone
        (|distance - focus_distance| > depth_of_field / 2), ``blur_per_mm`` px of sigma per mm."""
        near, far, cfg = self.cfg.near, self.cfg.far, self.cfg
        distance = far * near / (far - (far - near) * depth_buffer)  # along the optical axis, mm
        sigma = cfg.blur_per_mm * np.maximum(0.0, np.abs(distance - cfg.focus_distance) - cfg.depth_of_field / 2)
        levels = np.asarray(self.BLUR_LEVELS)
        nearest = np.digitize(sigma, (levels[1:] + levels[:-1]) / 2, right=True)  # the nearest level (ties: the lower)
        out = img.copy()
        for i in np.unique(nearest):
            if levels[i] > 0:
                mask = nearest == i
                rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
                # blur only the box of this level's pixels, widened by the kernel's reach: inside
                # the image that box sees the same pixels as a whole-image blur, at its edges the
                # same reflected border, so the result is the same
                reach = int(np.ceil(4 * levels[i])) + 1  # as BLUR_REACH, for this level
                r0, r1 = max(0, rows[0] - reach), min(img.shape[0], rows[-1] + 1 + reach)
                c0, c1 = max(0, cols[0] - reach), min(img.shape[1], cols[-1] + 1 + reach)
                blurred = cv2.GaussianBlur(img[r0:r1, c0:c1], (0, 0), float(levels[i]))
                box = mask[r0:r1, c0:c1]
                out[r0:r1, c0:c1][box] = blurred[box]
        return out


class Light:
    def __init__(self, name: str, cfg):
        self.name = name
        self.direction = np.asarray(cfg.direction, float)
        if np.linalg.norm(self.direction) == 0:
            raise ConfigError(f"cell.lights.{name}.direction", "expected a non-zero vector")
        self.intensity = float(cfg.intensity)

    def set(self, intensity: float) -> None:
        self.intensity = max(0.0, float(intensity))


def combine_lights(lights: dict[str, Light]) -> dict:
    """TinyRenderer shades with one directional light: sum the intensities, average the
    directions weighted by intensity. Intensity 0 everywhere renders black."""
    total = sum(l.intensity for l in lights.values())
    if total <= 0:
        return dict(lightDirection=[0, 0, 1], lightAmbientCoeff=0.0, lightDiffuseCoeff=0.0,
                    lightSpecularCoeff=0.0)
    direction = sum(l.intensity * l.direction / np.linalg.norm(l.direction) for l in lights.values())
    if np.linalg.norm(direction) < 1e-9:
        direction = np.array([0.0, 0.0, 1.0])
    return dict(lightDirection=list(direction / np.linalg.norm(direction) * 1000.0),
                lightColor=[1.0, 1.0, 1.0], lightDistance=1000.0,
                lightAmbientCoeff=0.35 * min(total, 2.0), lightDiffuseCoeff=0.6 * min(total, 2.0),
                lightSpecularCoeff=0.05 * min(total, 2.0))
