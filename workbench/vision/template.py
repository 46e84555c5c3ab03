"""Grayscale pattern matching as a Matrox-MIL-style vision engineer uses it: teach a model once from
an image, then find it at any position and at an angle within a range by normalized
cross-correlation (``cv2.TM_CCOEFF_NORMED``, insensitive to the light level), with sub-pixel
position and sub-step angle; then map the match onto a world plane.

Conventions (the same as ``workbench.cell.camera.Camera.project``):

* pixel coordinates (u, v) are continuous: the pixel at row r, column c covers u in [c, c+1),
  v in [r, r+1); u points right, v points down;
* angles are counter-clockwise as the image is displayed (from +u towards -v), the convention of
  ``cv2.getRotationMatrix2D``; ``Match.angle_deg`` is the part's rotation since the template was
  taught. World yaws are counter-clockwise about +z seen from above.

A match is where the template's reference point lands in the image content. PyBullet's
TinyRenderer draws about (+0.5, -0.5) px off ``Camera.project``: teach the reference at the
projection of a known pose (as the tests do) and that constant offset cancels.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from workbench.units import wrap_deg

FORMAT = "workbench.vision.template/1"
MIN_CONTRAST = 1.0  # gray levels: std of a taught pattern below this is a flat crop


@dataclass(frozen=True)
class Match:
    u: float  # px, where the template's reference point is in the image
    v: float
    angle_deg: float  # rotation since teaching, counter-clockwise on the displayed image
    score: float  # normalized correlation at the best discrete position/angle, in [-1, 1]


def to_gray(image: np.ndarray, what: str = "image") -> np.ndarray:
    """float32 (H, W) gray levels of a gray, RGB or RGBA image (PyBullet renders RGB)."""
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        code = cv2.COLOR_RGB2GRAY if img.shape[2] == 3 else cv2.COLOR_RGBA2GRAY
        img = cv2.cvtColor(img if img.dtype == np.uint8 else img.astype(np.float32), code)
    elif img.ndim != 2:
        raise ValueError(f"{what}: got shape {img.shape}, expected (H, W) gray or (H, W, 3) RGB")
    if img.size == 0:
        raise ValueError(f"{what}: empty image {img.shape}")
    return img.astype(np.float32)


def _disc(h: int, w: int) -> np.ndarray:
    yy, xx = np.mgrid[:h, :w]
    r = min(h, w) / 2
    return (xx + 0.5 - w / 2) ** 2 + (yy + 0.5 - h / 2) ** 2 <= r * r


@dataclass(eq=False)  # arrays: compare fields explicitly
class Template:
    """A taught gray pattern. ``ref`` is the reference point in pattern pixel coordinates (what
    ``find`` locates); ``mask`` (bool, True = compared) lets rotated matching ignore the corners;
    ``taught_uv`` is where the reference point was in the teach image."""

    pattern: np.ndarray
    ref: tuple[float, float]
    mask: np.ndarray | None = None
    name: str = ""
    taught_uv: tuple[float, float] | None = None

    def __post_init__(self):
        self.pattern = to_gray(self.pattern, f"template {self.name!r}")
        h, w = self.pattern.shape
        if h < 3 or w < 3:
            raise ValueError(f"template {self.name!r}: got {w}x{h} px, expected at least 3x3")
        if self.mask is not None:
            self.mask = np.asarray(self.mask, bool)
            if self.mask.shape != (h, w):
                raise ValueError(f"template {self.name!r}: mask shape {self.mask.shape}, expected {(h, w)}")
        values = self.pattern[self.mask] if self.mask is not None else self.pattern
        if values.size == 0 or values.std() < MIN_CONTRAST:
            raise ValueError(f"template {self.name!r}: no contrast (std {values.std() if values.size else 0:.2f} "
                             f"gray levels, expected >= {MIN_CONTRAST}); teach it where the part is visible and lit")
        self.ref = (float(self.ref[0]), float(self.ref[1]))

    @property
    def shape(self) -> tuple[int, int]:
        return self.pattern.shape

    @classmethod
    def cut(cls, image: np.ndarray, center_uv, size_px, name: str = "", circular: bool = True) -> "Template":
        """Crop ``size_px`` (an int or (w, h)) around ``center_uv``; the reference point is
        ``center_uv`` itself (the crop's centre, to within the half pixel the crop is snapped by).
        ``circular`` masks the crop to its inscribed disc so rotated matching ignores the corners."""
        gray = to_gray(image)
        w, h = (int(size_px), int(size_px)) if np.isscalar(size_px) else (int(size_px[0]), int(size_px[1]))
        cu, cv = float(center_uv[0]), float(center_uv[1])
        x0, y0 = int(round(cu - w / 2)), int(round(cv - h / 2))
        H, W = gray.shape
        if w < 3 or h < 3:
            raise ValueError(f"template {name!r}: size {w}x{h} px, expected at least 3x3")
        if x0 < 0 or y0 < 0 or x0 + w > W or y0 + h > H:
            raise ValueError(f"template {name!r}: a {w}x{h} px crop around (u, v) = ({cu:.1f}, {cv:.1f}) leaves "
                             f"the {W}x{H} px image")
        return cls(gray[y0:y0 + h, x0:x0 + w].copy(), (cu - x0, cv - y0), _disc(h, w) if circular else None,
                   name, (cu, cv))

    # -- storage: .npz (exact), or .png (gray, alpha = mask) + a .json side file ---------------
    def save(self, path) -> Path:
        path = Path(path)
        meta = {"format": FORMAT, "name": self.name, "ref": list(self.ref),
                "taught_uv": None if self.taught_uv is None else list(self.taught_uv)}
        if path.suffix == ".npz":
            np.savez(path, pattern=self.pattern, mask=np.ones(0, bool) if self.mask is None else self.mask,
                     meta=np.array(json.dumps(meta)))
        elif path.suffix == ".png":
            gray = self.pattern.astype(np.uint8)
            if not np.array_equal(gray, self.pattern):
                raise ValueError(f"{path}: the pattern of template {self.name!r} is not 8-bit gray levels "
                                 "(e.g. an edge image); save it as .npz")
            alpha = np.full_like(gray, 255) if self.mask is None else self.mask.astype(np.uint8) * 255
            if not cv2.imwrite(str(path), np.dstack([gray, gray, gray, alpha])):
                raise ValueError(f"{path}: could not write the PNG")
            meta["masked"] = self.mask is not None
            path.with_suffix(".json").write_text(json.dumps(meta, indent=1) + "\n")
        else:
            raise ValueError(f"{path}: got suffix {path.suffix!r}, expected .npz or .png")
        return path

    @classmethod
    def load(cls, path) -> "Template":
        path = Path(path)
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                missing = {"pattern", "mask", "meta"} - set(z.files)
                if missing:
                    raise ValueError(f"{path}: missing arrays {sorted(missing)}, expected pattern, mask, meta")
                pattern, mask, meta = z["pattern"], z["mask"], json.loads(str(z["meta"]))
            mask = mask if mask.size else None
        elif path.suffix == ".png":
            side = path.with_suffix(".json")
            if not side.exists():
                raise ValueError(f"{path}: missing its side file {side.name} (ref, name)")
            meta = json.loads(side.read_text())
            img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if img is None or img.ndim != 3 or img.shape[2] != 4:
                raise ValueError(f"{path}: expected a 4-channel PNG written by Template.save")
            pattern, mask = img[:, :, 0], (img[:, :, 3] > 127 if meta.get("masked") else None)
        else:
            raise ValueError(f"{path}: got suffix {path.suffix!r}, expected .npz or .png")
        if meta.get("format") != FORMAT or "ref" not in meta:
            raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r} with a 'ref' field")
        taught = meta.get("taught_uv")
        return cls(pattern, tuple(meta["ref"]), mask, meta.get("name", ""), None if taught is None else tuple(taught))


# -- matching -----------------------------------------------------------------------------------
def _rotated(pattern: np.ndarray, mask: np.ndarray | None, angle_deg: float):
    """The pattern (and mask, as uint8) rotated about its centre, counter-clockwise on display."""
    if angle_deg == 0.0:
        return pattern, None if mask is None else mask.astype(np.uint8)
    h, w = pattern.shape
    M = cv2.getRotationMatrix2D(((w - 1) / 2, (h - 1) / 2), angle_deg, 1.0)
    rot = cv2.warpAffine(pattern, M, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    if mask is None:
        return rot, None
    return rot, cv2.warpAffine(mask.astype(np.uint8), M, (w, h), flags=cv2.INTER_NEAREST, borderValue=0)


def _scan(gray, pattern, mask, angles, box=None) -> np.ndarray:
    """Score maps (n_angles, ny, nx) of the pattern's top-left corner over ``box`` = (x0, y0, x1,
    y1), inclusive top-left positions (None: everywhere)."""
    h, w = pattern.shape
    if box is not None:
        x0, y0, x1, y1 = box
        gray = gray[y0:y1 + h, x0:x1 + w]
    maps = []
    for a in angles:
        pat, msk = _rotated(pattern, mask, float(a))
        maps.append(cv2.matchTemplate(gray, pat, cv2.TM_CCOEFF_NORMED, mask=msk))
    maps = np.nan_to_num(np.asarray(maps), nan=-1.0, posinf=-1.0, neginf=-1.0)  # flat windows
    return np.clip(maps, -1.0, 1.0)


def _vertex(a: float, b: float, c: float) -> float:
    """Offset in [-0.5, 0.5] of the vertex of the parabola through (-1, a), (0, b), (1, c)."""
    d = a - 2 * b + c
    return 0.0 if d >= 0 else float(np.clip(0.5 * (a - c) / d, -0.5, 0.5))


def _peak(maps: np.ndarray, angles: np.ndarray, step: float, origin, template: Template) -> Match:
    """Best (angle, position) of the score maps, refined by parabolas through its neighbours."""
    k, y, x = np.unravel_index(int(np.argmax(maps)), maps.shape)
    best = maps[k]
    dx = _vertex(best[y, x - 1], best[y, x], best[y, x + 1]) if 0 < x < best.shape[1] - 1 else 0.0
    dy = _vertex(best[y - 1, x], best[y, x], best[y + 1, x]) if 0 < y < best.shape[0] - 1 else 0.0
    per_angle = maps[:, max(0, y - 2):y + 3, max(0, x - 2):x + 3].max(axis=(1, 2))  # at this place only
    da = _vertex(*per_angle[k - 1:k + 2]) if 0 < k < len(angles) - 1 else 0.0
    angle = float(angles[k]) + da * step
    # the reference point, rotated with the pattern about its centre
    h, w = template.shape
    c = np.array([w / 2, h / 2])
    t = math.radians(angle)
    rot = np.array([[math.cos(t), math.sin(t)], [-math.sin(t), math.cos(t)]])
    ru, rv = c + rot @ (np.asarray(template.ref) - c)
    return Match(float(origin[0] + x + dx + ru), float(origin[1] + y + dy + rv), angle, float(best[y, x]))


def _angle_grid(angles, step: float) -> np.ndarray:
    lo, hi = (float(a) for a in angles)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"angles: got ({lo}, {hi}), expected a non-empty range (min <= max) in degrees")
    if not step > 0:
        raise ValueError(f"step: got {step}, expected a positive angle step in degrees")
    n = int(math.floor((hi - lo) / step + 1e-9)) + 1
    if n > 3601:
        raise ValueError(f"angles/step: {n} angles, expected at most 3601")
    return lo + step * np.arange(n)


def _candidates(maps: np.ndarray, radius: int, k: int) -> list[tuple[int, int, int]]:
    """Up to k local maxima (angle index, y, x) of score maps over (angle, y, x), best first:
    maxima over ``radius`` px and the neighbouring angles, so one place may give two angles (a
    square near +-45 deg looks alike at both ends of the range)."""
    size = 2 * max(1, radius) + 1
    spatial = np.array([cv2.dilate(m, np.ones((size, size), np.uint8)) for m in maps])
    around = np.maximum(spatial, np.maximum(np.roll(spatial, 1, axis=0), np.roll(spatial, -1, axis=0)))
    if len(maps) > 1:  # no wrap-around between the range's ends
        around[0], around[-1] = np.maximum(spatial[0], spatial[1]), np.maximum(spatial[-1], spatial[-2])
    ks, ys, xs = np.nonzero((maps >= around) & (maps > -1.0))
    order = np.argsort(-maps[ks, ys, xs])[:k]
    found = [(int(ks[i]), int(ys[i]), int(xs[i])) for i in order]
    return found or [tuple(int(i) for i in np.unravel_index(int(np.argmax(maps)), maps.shape))]


def find(image: np.ndarray, template: Template, angles=(-45.0, 45.0), step: float = 1.0,
         min_score: float = 0.6, coarse_to_fine: bool = True, candidates: int = 3) -> Match | None:
    """The best match of ``template`` in ``image`` (gray or RGB) at an angle of the grid
    angles[0], angles[0] + step, ... <= angles[1] (deg), refined below the pixel and the step;
    None when its score is below ``min_score`` (a dark image, a missing part).

    ``coarse_to_fine`` first scans a half-resolution image at a coarse angle step (the pattern's
    rim moving ~1 px per step there), then rescans at full resolution and the fine step only
    around the ``candidates`` best coarse peaks; False scans every angle over the whole image."""
    gray = to_gray(image)
    if not isinstance(template, Template):
        raise ValueError(f"template: got {type(template).__name__}, expected a Template")
    if not -1.0 <= min_score <= 1.0:
        raise ValueError(f"min_score: got {min_score}, expected a correlation in [-1, 1]")
    h, w = template.shape
    H, W = gray.shape
    if h > H or w > W:
        raise ValueError(f"template {template.name!r} ({w}x{h} px) is bigger than the image ({W}x{H} px)")
    grid = _angle_grid(angles, step)
    pattern, mask = template.pattern, template.mask
    if not coarse_to_fine or min(h, w) < 16 or len(grid) < 3:
        maps = _scan(gray, pattern, mask, grid)
        match = _peak(maps, grid, step, (0, 0), template)
        return match if match.score >= min_score else None

    # coarse: half resolution, every n-th angle of the grid (and its last one)
    small, spat = cv2.pyrDown(gray), cv2.pyrDown(pattern)
    smask = None if mask is None else cv2.resize(mask.astype(np.uint8), spat.shape[::-1],
                                                 interpolation=cv2.INTER_NEAREST).astype(bool)
    n = max(1, int(math.degrees(1.0 / (min(h, w) / 4)) / step))
    coarse = np.unique(np.r_[np.arange(0, len(grid), n), len(grid) - 1])
    cmaps = _scan(small, spat, smask, grid[coarse])
    best = None
    for j, y, x in _candidates(cmaps, min(h, w) // 8, candidates):
        i = coarse[j]
        ks = np.arange(max(0, i - n), min(len(grid), i + n + 1))
        m = 4  # px at full resolution: the half-resolution peak's uncertainty, and a margin to fit
        box = (max(0, 2 * x - m), max(0, 2 * y - m), min(W - w, 2 * x + m), min(H - h, 2 * y + m))
        match = _peak(_scan(gray, pattern, mask, grid[ks], box), grid[ks], step, box[:2], template)
        if best is None or match.score > best.score:
            best = match
    return best if best.score >= min_score else None


# -- pixels <-> world -----------------------------------------------------------------------------
def _camera(K, world_to_cam) -> tuple[np.ndarray, np.ndarray]:
    K, T = np.asarray(K, float), np.asarray(world_to_cam, float)
    if K.shape != (3, 3):
        raise ValueError(f"K: got shape {K.shape}, expected (3, 3) intrinsics")
    if T.shape != (4, 4):
        raise ValueError(f"world_to_cam: got shape {T.shape}, expected a (4, 4) transform")
    return K, T


def pixel_to_plane(K, world_to_cam, uv, z: float) -> np.ndarray:
    """World points (x, y, z) mm where the rays of pixels ``uv`` ((2,) or (n, 2)) meet the plane
    z = const; ``world_to_cam`` in OpenCV axes (x right, y down, z forward), as ``Camera``'s."""
    K, T = _camera(K, world_to_cam)
    uv = np.asarray(uv, float)
    pts = np.atleast_2d(uv)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"uv: got shape {uv.shape}, expected (2,) or (n, 2) pixel coordinates")
    inv = np.linalg.inv(T)  # not R^T: a view matrix from float32 OpenGL is orthonormal to ~1e-7 only
    centre = inv[:3, 3]
    rays = (inv[:3, :3] @ np.linalg.solve(K, np.c_[pts, np.ones(len(pts))].T)).T
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (z - centre[2]) / rays[:, 2]
    if not np.all(np.isfinite(s) & (s > 0)):
        raise ValueError(f"pixel_to_plane: the plane z = {z} mm is parallel to or behind the camera "
                         f"(at z = {centre[2]:.1f} mm) for some pixels")
    out = centre + s[:, None] * rays
    return out[0] if uv.ndim == 1 else out


def plane_homography(K, world_to_cam, z: float) -> np.ndarray:
    """3x3 H mapping pixels to the plane z = const: (x, y, 1) ~ H @ (u, v, 1)."""
    K, T = _camera(K, world_to_cam)
    to_pixels = K @ np.c_[T[:3, :2], T[:3, 2] * z + T[:3, 3]]
    return np.linalg.inv(to_pixels)


def _mapper(mapping, what: str):
    """px -> world (x, y) mm function of a scalar mm/px (x = s u, y = -s v: image up = world +y,
    a camera looking down), a 2x2 linear map or a 3x3 homography."""
    if callable(mapping):
        return mapping
    A = np.asarray(mapping, float)
    if A.ndim == 0:
        if not A > 0:
            raise ValueError(f"{what}: got {float(A)}, expected a positive mm per pixel")
        A = np.diag([float(A), -float(A)])
    if A.shape == (2, 2):
        return lambda uv: np.atleast_2d(uv) @ A.T
    if A.shape == (3, 3):
        def homography(uv):
            q = np.c_[np.atleast_2d(uv), np.ones(len(np.atleast_2d(uv)))] @ A.T
            return q[:, :2] / q[:, 2:3]
        return homography
    raise ValueError(f"{what}: got shape {A.shape}, expected a scalar mm/px, a 2x2 or a 3x3 px->mm mapping")


def _world(match: Match, to_world) -> tuple[np.ndarray, float]:
    """World position and yaw change of a match: its direction at angle_deg (counter-clockwise on
    display: (cos, -sin) in (u, v) since v points down) and at 0, both mapped through to_world."""
    t = math.radians(match.angle_deg)
    c = np.array([match.u, match.v])
    p0, p1, p2 = to_world(np.array([c, c + (1.0, 0.0), c + (math.cos(t), -math.sin(t))]))[:, :2]
    a0, a1 = (math.degrees(math.atan2(q[1] - p0[1], q[0] - p0[0])) for q in (p1, p2))
    return p0, wrap_deg(a1 - a0)


def tray_pose(image, template: Template, camera_K, world_to_cam, plane_z: float,
              taught_yaw_deg: float = 0.0, **find_kw) -> dict | None:
    """World pose of a part lying on the plane z = ``plane_z`` mm (the template's face), from a
    camera image: x_mm, y_mm, yaw_deg (``taught_yaw_deg``, its yaw when the template was taught,
    plus the rotation found, mapped through the camera so a mirrored view flips its sign), score,
    and the match's u, v, angle_deg. None when ``find`` finds nothing."""
    match = find(image, template, **find_kw)
    if match is None:
        return None
    xy, dyaw = _world(match, lambda uv: pixel_to_plane(camera_K, world_to_cam, uv, plane_z))
    return {"x_mm": float(xy[0]), "y_mm": float(xy[1]), "yaw_deg": wrap_deg(taught_yaw_deg + dyaw),
            "score": match.score, "u": match.u, "v": match.v, "angle_deg": match.angle_deg}


def pose_error(target_image, basal_image, target_template: Template, basal_template: Template,
               mm_per_px, target_mm_per_px=None, **find_kw) -> dict | None:
    """Basal-minus-target offset of two parts imaged on one image plane (seed 000's CAM: the
    target part from below, the basal part from above).

    ``mm_per_px`` maps basal-image pixels to the common world plane: a scalar s (x = s u,
    y = -s v, i.e. image up = world +y as seen from above), a 2x2 linear map or a 3x3 homography
    (e.g. ``plane_homography``); ``target_mm_per_px`` maps the target image (default: the same;
    give a mirrored map for a camera looking up). Returns du, dv (px, basal - target), dx_mm,
    dy_mm (world), dyaw_deg (basal's rotation since teaching minus the target's, counter-clockwise
    seen from above) and both scores; None when either part is not found."""
    to_basal = _mapper(mm_per_px, "mm_per_px")
    to_target = to_basal if target_mm_per_px is None else _mapper(target_mm_per_px, "target_mm_per_px")
    target = find(target_image, target_template, **find_kw)
    basal = find(basal_image, basal_template, **find_kw) if target is not None else None
    if basal is None:
        return None
    (pt, yt), (pb, yb) = _world(target, to_target), _world(basal, to_basal)
    return {"du": basal.u - target.u, "dv": basal.v - target.v, "dx_mm": float(pb[0] - pt[0]),
            "dy_mm": float(pb[1] - pt[1]), "dyaw_deg": wrap_deg(yb - yt),
            "target_score": target.score, "basal_score": basal.score}
