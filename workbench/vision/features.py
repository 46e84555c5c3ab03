"""Positional and directional image features of a cylindrical object by contour primitives, in the
spirit of seed 001's CPIE (section V, VII.B.2): two straight side edges and the end edge of the
object's silhouette against a backlight, from a grayscale image, in a region of interest (ROI).

The positional feature is the middle point of the object's end (u, v) px, the directional one the
inclined angle θ of the object's axis in the image.

Conventions (pixels as in ``workbench.cell.camera.Camera.project``: u right, v down; the pixel at
row r, column c covers u in [c, c+1), v in [r, r+1), so its sample sits at (c + 0.5, r + 0.5)):

* θ (deg) is the angle of the axis *line*, measured as in ``workbench.vision.frames`` (in the
  displayed image from +u, counter-clockwise as displayed; direction in pixels (cos θ, -sin θ)),
  folded into (0°, 180°]: an upright object has θ = 90° whichever end is the feature, so two
  aligned objects report the same θ (the paper's 90.002°). θ < 90° leans the object's upper part
  to the right as displayed.
* ``end`` names which end of the silhouette in the ROI is the feature: "bottom" (largest v, e.g.
  the sleeve's lower end) or "top" (smallest v, e.g. the cavity's upper end). The object's axis
  must lie within about ±20° of the image's vertical.
* the end midpoint is where the axis (the mid-line of the two fitted side lines) meets the end
  edge. The end edge is fitted as a quadratic across the axis, t = c0 + c1 s + c2 s² (t along the
  axis, s across it), not a straight line: a camera looking down on a cylinder (or at a cylinder
  tilted towards it) sees its end rim as half an ellipse, whose vertex on the axis is the
  silhouette's end. In a horizontal view c2 ≈ 0 and it is the paper's straight end line.

Algorithm (``extract``): the ROI's gray levels are split by Otsu's threshold (dark object on a
bright backlight, so any light level works); the largest dark blob gives a coarse outline, its end
row and width w. Edges are then located with sub-pixel precision where each gray profile crosses
the mid level between the background's level (the 90th percentile of the ROI's bright class) and
the object's level next to that edge (the profile's darkest value within 0.15 w inside it: the
cylinders' shading darkens towards their silhouettes, and a chamfer or an end face seen from above
has its own level): along rows for the side edges, along columns for the end edge. Under the
depth-of-field blur of ``Camera._defocus`` (each pixel blurred by its own depth: the background
by 8 px, so a dark halo surrounds each object) both sides of an edge meet at about that mid level,
so the crossing stays on the edge whether or not the object is in focus. Another dark object
nearby (a needle beside the sleeve, a gripper's finger, the other object's end across a narrow
gap) adds its halo and the background beside the edge may stay below that level: then the level
goes 90% of the way from the object's level to the brightest level within reach of the edge, and
where the blob's boundary is a sharp step (at least 0.4 of the contrast) whose bright side is
below the level, the edge is that step. The side edges are used
only on a stretch near the end (from ``side_band[0]`` to ``side_band[1]`` object widths from the
end, and only while the blob keeps its width near the end): that skips the corner rounding and the
end's ellipse, and the gripper's fingers further up. Lines are fitted by least squares with
iterative outlier rejection (3 robust sigmas).

Limits (see the README's accuracy table): the renderer does not antialias, so a vertical edge is
quantized to whole pixels (over a short stretch of side edges, as a needle's, a one-pixel step
tilts θ by degrees); another dark object closer to the end than the ROI's margin merges with it;
a lit chamfer or end face brighter than the mid level counts as background.

``ground_truth`` gives the same feature from the part's pose and the camera's projection, see its
docstring; ``Tracker`` keeps the ROI on a moving feature over an image sequence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from workbench.vision.template import to_gray

ENDS = ("bottom", "top")
RENDER_OFFSET = (0.5, -0.5)  # px: where TinyRenderer draws a point relative to Camera.project


@dataclass(frozen=True)
class Feature:
    """An object's end midpoint (u, v) px and axis angle θ (deg, folded into (0, 180], upright =
    90°), with quality figures: ``contrast`` (background minus object gray level), ``width`` (px,
    between the fitted side lines at the end), ``edges_used`` (left side, right side, end edge
    points kept by the fits) and ``residual`` (px, rms of the kept points about their fits)."""

    u: float
    v: float
    theta: float
    contrast: float = 0.0
    width: float = 0.0
    edges_used: tuple[int, int, int] = (0, 0, 0)
    residual: float = 0.0
    silhouette: tuple[float, float] | None = None  # the silhouette's end (u, v) px, where not (u, v)

    @property
    def end_point(self) -> tuple[float, float]:
        """Where the silhouette ends (u, v) px: the feature itself, or its ``silhouette`` point."""
        return self.silhouette if self.silhouette is not None else (self.u, self.v)

    def as_array(self) -> np.ndarray:
        """[u, v, θ] (px, px, deg)."""
        return np.array([self.u, self.v, self.theta])


def fold_theta(direction) -> float:
    """Angle (deg, in (0, 180]) of the image line along a pixel direction (du, dv), in the
    displayed counter-clockwise convention of ``workbench.vision.frames``."""
    du, dv = float(direction[0]), float(direction[1])
    t = math.degrees(math.atan2(-dv, du)) % 180.0
    return 180.0 if t == 0.0 else t


def _check_end(end: str) -> None:
    if end not in ENDS:
        raise ValueError(f"end: got {end!r}, expected one of {ENDS}")


def _robust_fit(x: np.ndarray, y: np.ndarray, degree: int, min_points: int, iterations: int = 4,
                floor: float = 0.15):
    """Polynomial y(x) by least squares, dropping points beyond 3 robust sigmas (at least ``floor``
    px) and refitting; (coefficients highest power first, kept mask) or None."""
    keep = np.isfinite(x) & np.isfinite(y)
    if keep.sum() < min_points:
        return None
    coef = None
    for _ in range(iterations):
        coef = np.polyfit(x[keep], y[keep], degree)
        res = np.abs(y - np.polyval(coef, x))
        sigma = 1.4826 * np.median(res[keep])
        new = np.isfinite(res) & (res <= max(3.0 * sigma, floor))
        if new.sum() < min_points:
            break
        if np.array_equal(new, keep):
            break
        keep = new
    if keep.sum() < min_points:
        return None
    coef = np.polyfit(x[keep], y[keep], degree)
    return coef, keep


def _edge(profile: np.ndarray, coarse: int, inside: int, bg: float, reach: int, window: int) -> float:
    """Sub-pixel position (continuous: sample i sits at i + 0.5) of the edge near sample ``coarse``
    (the blob's first dark sample there), the object lying towards ``inside`` (+1: higher indices,
    -1: lower): where the profile crosses the mid level between ``bg`` and the object's level next
    to the edge (the darkest sample within ``window`` samples inside), within ``reach`` samples of
    ``coarse`` (lowered where a nearby object's halo keeps the background below it, see the
    module's docstring); NaN if it does not."""
    n = len(profile)
    if not 0 <= coarse < n:
        return math.nan
    lo_in, hi_in = sorted((coarse, coarse + inside * window))
    obj = float(profile[max(0, lo_in):min(n, hi_in + 1)].min())
    if bg - obj <= 0:
        return math.nan
    level = 0.5 * (obj + bg)
    lo, hi = max(0, coarse - reach), min(n - 1, coarse + reach)
    a, b = profile[lo:hi], profile[lo + 1:hi + 1]
    # another object's halo nearby darkens the background beside the edge, below the mid level:
    peak = float(profile[lo:hi + 1].max())
    if peak <= level:  # in a narrow gap, go 90% of the way to the gap's brightest level
        level = obj + 0.9 * (peak - obj)
    if 0 <= coarse - inside < n:  # a sharp step at the blob's boundary whose bright side stays
        bright = float(profile[coarse - inside])  # below the level: the edge is that step
        if bright - float(profile[coarse]) >= 0.4 * (bg - obj) and bright <= level:
            level = bright - 1e-3
    rising = inside < 0  # object (dark) at lower indices: the profile rises through the edge
    idx = np.flatnonzero((a <= level) & (b > level)) if rising else np.flatnonzero((a > level) & (b <= level))
    if idx.size == 0:
        return math.nan
    pos = lo + idx + 0.5 + (level - a[idx]) / (b[idx] - a[idx])
    near = coarse if inside > 0 else coarse + 1.0  # the boundary of the coarse sample on the outside
    return float(pos[np.argmin(np.abs(pos - near))])


def _rim_centre(s: np.ndarray, t: np.ndarray, rho: float) -> float:
    """Where (along the axis, t) the centre of the end's rim ellipse lies, from end edge points
    (s across the axis, t along it towards the end) and the rim's projected half-width ``rho`` (px):
    t = t_c + b sqrt(1 - (s/ρ)²), linear least squares in (t_c, b), b >= 0. In a level view b ≈ 0
    and t_c is the silhouette's end."""
    arc = np.sqrt(np.clip(1.0 - (s / rho) ** 2, 0.0, None))
    (tc, b), *_ = np.linalg.lstsq(np.c_[np.ones_like(arc), arc], t, rcond=None)
    return float(tc) if b > 0 else float(np.mean(t))


POINTS = ("silhouette", "centre")


def extract(image, roi, end: str, *, min_contrast: float = 20.0, side_band=(0.2, 1.5),
            end_span: float = 0.5, width_tolerance: float = 0.04, min_points: int = 8,
            point: str = "silhouette", rim_ratio: float = 1.0):
    """The feature of the object whose ``end`` ("bottom" or "top") is in ``roi`` = (u0, v0, u1, v1)
    px (clipped to the image), or None: no object, contrast (background minus object gray level)
    below ``min_contrast`` (e.g. the lights off), or too few edge points for a fit.

    ``image``: (H, W) gray or (H, W, 3) RGB. The ROI should hold the end, both side edges with some
    background beside them, and a stretch of the sides; nothing else dark should reach the end
    (another object's end in the ROI, closer than its margin, is taken for this one's if larger).
    ``side_band``: the side edges are used from side_band[0] to side_band[1] object widths from
    the end, stopping where the dark blob's width departs from its width near the end by more than
    ``width_tolerance`` (a fraction of the width: the gripper's fingers). ``end_span``: the end
    edge is used across the central ±end_span half-widths of the object. ``point``: "silhouette"
    (the silhouette's end on the axis) or "centre" (the end face's centre: the centre of the rim
    ellipse fitted to the end edge, ``_rim_centre``, the rim's half-width being ``rim_ratio`` of the object's: less than 1 for a
    chamfered end, whose face rim ends the silhouette; the silhouette's end is then the feature's
    ``silhouette``). Two views see the same object point at the centre, whatever their elevation."""
    _check_end(end)
    if point not in POINTS:
        raise ValueError(f"point: got {point!r}, expected one of {POINTS}")
    gray = to_gray(image)
    H, W = gray.shape
    u0, v0, u1, v1 = (int(round(float(x))) for x in roi)
    u0, v0, u1, v1 = max(0, u0), max(0, v0), min(W, u1), min(H, v1)
    if u1 - u0 < 16 or v1 - v0 < 16:
        return None
    sub = gray[v0:v1, u0:u1]
    if end == "top":  # work with the end at the bottom of the array; map back at the end
        sub = sub[::-1]
    sub = np.ascontiguousarray(sub, np.float32)
    h, w = sub.shape

    g8 = np.clip(sub, 0, 255).astype(np.uint8)
    if int(g8.max()) - int(g8.min()) < min_contrast:
        return None
    otsu, _ = cv2.threshold(g8, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    dark = (g8 <= otsu).astype(np.uint8)
    dark = cv2.morphologyEx(dark, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(dark, connectivity=8)
    if n < 2:
        return None
    blob_id = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    blob = labels == blob_id
    if blob.sum() < 100 or (~dark.astype(bool)).sum() < 100:
        return None
    rows = np.flatnonzero(blob.any(axis=1))
    left = np.full(h, -1)
    right = np.full(h, -1)
    left[rows] = blob[rows].argmax(axis=1)
    right[rows] = w - 1 - blob[rows, ::-1].argmax(axis=1)
    width = np.where(left >= 0, right - left + 1, 0)
    # coarse end: the last row (towards the end) whose blob is at least half as wide as usual
    typical = np.median(width[rows])
    wide = np.flatnonzero(width >= 0.5 * typical)
    if wide.size == 0:
        return None
    e = int(wide.max())
    # the object's width near the end, just beyond the end's rounding
    near = width[max(0, e - int(0.45 * typical)):max(1, e - int(side_band[0] * typical))]
    near = near[near > 0]
    if near.size < 3:
        return None
    w0 = float(np.median(near))
    first, last = e - int(math.ceil(side_band[0] * w0)), e - int(side_band[1] * w0)
    band = []
    for r in range(first, max(last, -1), -1):
        if abs(width[r] - w0) > max(2.0, width_tolerance * w0):
            if r < e - 0.3 * w0:  # beyond the near stretch: a finger, another object; stop
                break
            continue
        band.append(r)
    if len(band) < min_points:
        return None
    band = np.array(band)

    # levels: object near the end (inside the band, away from its edges), background (bright class)
    inner = [sub[r, left[r] + int(0.2 * w0):right[r] - int(0.2 * w0)] for r in band[::2]]
    obj = float(np.median(np.concatenate(inner))) if inner else float(np.median(sub[blob]))
    bright = sub[g8 > otsu]
    bg = float(np.percentile(bright, 90)) if bright.size else 0.0
    contrast = bg - obj
    if contrast < min_contrast:
        return None
    reach, window = int(max(6, 0.06 * w0)), int(max(8, 0.15 * w0))

    lu = np.array([_edge(sub[r], left[r], +1, bg, reach, window) for r in band])
    ru = np.array([_edge(sub[r], right[r], -1, bg, reach, window) for r in band])
    vr = band + 0.5
    fl = _robust_fit(vr, lu, 1, min_points)
    fr = _robust_fit(vr, ru, 1, min_points)
    if fl is None or fr is None:
        return None
    (ml, ql), kl = fl
    (mr, qr), kr = fr
    # axis: the mid-line u = m v + q; unit direction a pointing towards the end (+v here)
    m, q = 0.5 * (ml + mr), 0.5 * (ql + qr)
    a = np.array([m, 1.0]) / math.hypot(m, 1.0)
    nrm = np.array([a[1], -a[0]])
    p0 = np.array([m * (e + 0.5) + q, e + 0.5])
    half = 0.5 * abs((mr * (e + 0.5) + qr) - (ml * (e + 0.5) + ql)) * a[1]  # perpendicular half-width

    # end edge: column profiles across the central part, crossing from the object to background
    cols = np.arange(int(math.floor(p0[0] - end_span * half)), int(math.ceil(p0[0] + end_span * half)) + 1)
    cols = cols[(cols >= 0) & (cols < w)]
    ends = []
    for c in cols:
        col_rows = np.flatnonzero(blob[:, c])
        if col_rows.size == 0:
            continue
        ends.append((c + 0.5, _edge(sub[:, c], int(col_rows.max()), -1, bg, reach, window)))
    if len(ends) < min_points:
        return None
    pts = np.array(ends) - p0
    s, t = pts @ nrm, pts @ a
    fe = _robust_fit(s, t, 2 if len(ends) >= 2 * min_points else 1, min_points)
    if fe is None:
        return None
    coef, ke = fe
    c0 = float(coef[-1])
    res = np.concatenate([(lu - (ml * vr + ql))[kl], (ru - (mr * vr + qr))[kr], (t - np.polyval(coef, s))[ke]])
    centre = _rim_centre(s[ke], t[ke], rim_ratio * half) if point == "centre" else c0

    def to_image(c):  # a point c px along the axis from p0, in image pixels
        pe = p0 + c * a
        return (u0 + pe[0], v1 - pe[1]) if end == "top" else (u0 + pe[0], v0 + pe[1])

    (u, v), tip = to_image(centre), to_image(c0)
    direction = (a[0], -a[1]) if end == "top" else (a[0], a[1])
    return Feature(float(u), float(v), fold_theta(direction), contrast=float(contrast), width=float(2.0 * half),
                   edges_used=(int(kl.sum()), int(kr.sum()), int(ke.sum())),
                   residual=float(np.sqrt(np.mean(res ** 2))),
                   silhouette=(float(tip[0]), float(tip[1])) if point == "centre" else None)


def end_geometry(part, end: str):
    """World geometry of a cylindrical part's end from its pose and spec: (end face centre, unit
    axis pointing out of the end, [(circle centre, radius), ...] of the end's outer rim circles,
    the part's rotation matrix).
    A chamfered end (a peg's top, ``cfg.chamfer``) has two: the end face (radius - chamfer) and
    the chamfer's base (radius, chamfer below the face)."""
    _check_end(end)
    pos, quat = part.pose()
    R = Rotation.from_quat(quat).as_matrix()
    axis = R[:, 2]
    extra = part.spec.extra
    bottom = np.asarray(pos, float) - extra["bottom_offset"] * axis
    top = bottom + extra["height"] * axis
    radius = float(extra["outer_radius"])
    centre, out = (top, axis) if end == "top" else (bottom, -axis)
    chamfer = 0.0
    cfg = getattr(part, "cfg", None)
    if end == "top" and cfg is not None and getattr(cfg, "kind", "") == "peg":
        chamfer = float(getattr(cfg, "chamfer", 0.0) or 0.0)
    circles = [(centre, radius)] if chamfer <= 0 else [(centre, radius - chamfer),
                                                      (centre - chamfer * out, radius)]
    return centre, out, circles, R


def ground_truth(camera, part, end: str, samples: int = 720, point: str = "silhouette") -> Feature:
    """The true feature of a cylindrical ``part`` (a ``workbench.cell.cell.Part``) in ``camera``.

    θ: from the projected axis (the two end face centres). End midpoint: the end's outer rim
    circle(s) (radius ``spec.extra["outer_radius"]`` at the end face; see ``end_geometry`` for a
    chamfer) are sampled and projected; the feature is where the projected axis line crosses the
    projected rim furthest out along the axis (out of the end: down for a bottom end in an upright
    image). In a horizontal view the rim projects to an almost flat ellipse and that is its
    middle; in a view from an angle α above (or a part tilted by α towards the camera) a bottom
    end's silhouette ends at the rim's nearest point, about r sin α below the face centre's
    projection, and a top end's at the
    rim's furthest point, above it: the silhouette's end, not the projected face centre. (Not the
    rim's extreme along the axis direction: for a nearly flat ellipse under perspective that point
    slides along it.) ``contrast`` is 0 and ``width`` the projected rim's extent across the axis.
    ``point="centre"``: the projection of the centre of the rim circle that ends the silhouette
    (the end face's centre; ``silhouette`` holds the silhouette's end), as ``extract`` measures it.

    The renderer (PyBullet's TinyRenderer) draws about (+0.5, -0.5) px off ``Camera.project``
    (see ``workbench.vision.template``); this function does not add that offset."""
    _check_end(end)
    if point not in POINTS:
        raise ValueError(f"point: got {point!r}, expected one of {POINTS}")
    centre, out, circles, R = end_geometry(part, end)
    other = centre - part.spec.extra["height"] * out
    c_px, o_px = camera.project(np.array([centre, other]))
    d = (c_px - o_px) / np.linalg.norm(c_px - o_px)  # image direction out of the end
    across = np.array([d[1], -d[0]])
    phi = np.linspace(0.0, 2 * math.pi, samples, endpoint=False)
    ex, ey = R[:, 0], R[:, 1]
    best, extent, rim_centre = None, 0.0, centre
    for cc, r in circles:
        px = camera.project(cc + r * (np.outer(np.cos(phi), ex) + np.outer(np.sin(phi), ey))) - c_px
        s, t = px @ across, px @ d
        extent = max(extent, float(np.ptp(s)))
        s2, t2 = np.roll(s, -1), np.roll(t, -1)
        hit = np.flatnonzero((s <= 0) != (s2 <= 0))  # the rim crosses the axis line between i, i + 1
        for i in hit:
            f = s[i] / (s[i] - s2[i])
            ti = t[i] + f * (t2[i] - t[i])
            if best is None or ti > best:
                best, rim_centre = ti, cc
    if best is None:  # cannot happen for a rim around the axis; keep the face centre
        best = 0.0
    tip = c_px + best * d
    if point == "silhouette":
        return Feature(float(tip[0]), float(tip[1]), fold_theta(d), width=extent)
    u, v = camera.project(np.array([rim_centre]))[0]
    return Feature(float(u), float(v), fold_theta(d), width=extent, silhouette=(float(tip[0]), float(tip[1])))


class Tracker:
    """Keeps an ROI of ``size`` = (width, height) px on one object's ``end`` over an image sequence.

    The ROI is centred across the axis on the last feature; along it the end sits ``margin`` px
    inside the ROI's end side (so the ROI reaches height - margin px into the object). ``start`` is
    the first guess (u, v) px, e.g. the projection of the nominal pose (``ground_truth`` at the
    nominal pose, or ``camera.project``). ``update(image)`` extracts, moves the ROI on success and
    returns the feature (None if lost: the ROI then stays)."""

    def __init__(self, end: str, size=(180, 110), start=None, margin: int = 12, **extract_options):
        _check_end(end)
        self.end, self.size, self.margin = end, (int(size[0]), int(size[1])), int(margin)
        if self.margin >= self.size[1]:
            raise ValueError(f"margin: got {margin}, expected below the ROI height {self.size[1]}")
        self.options = extract_options
        self.centre = None if start is None else (float(start[0]), float(start[1]))
        self.last: Feature | None = None

    def reset(self, start) -> None:
        self.centre, self.last = (float(start[0]), float(start[1])), None

    @property
    def roi(self) -> tuple[int, int, int, int]:
        if self.centre is None:
            raise ValueError("Tracker: no start position; pass start= or call reset()")
        (w, h), (u, v) = self.size, self.centre
        u0 = int(round(u - w / 2))
        if self.end == "bottom":
            v1 = int(round(v + self.margin))
            return u0, v1 - h, u0 + w, v1
        v0 = int(round(v - self.margin))
        return u0, v0, u0 + w, v0 + h

    def update(self, image) -> Feature | None:
        feature = extract(image, self.roi, self.end, **self.options)
        if feature is not None:
            self.centre, self.last = feature.end_point, feature
        return feature
