"""Reference frames attached to an object's image feature, and the two-view positional state
reduced by the epipolar constraint (seed 001, section V.A-B, eqs. 10 and 11).

Conventions (pixels as in ``workbench.cell.camera.Camera``: u right, v down):

* an image direction angle θ (deg) is measured in the *displayed* image from the +u axis,
  counter-clockwise as displayed (from +u towards -v, as in ``workbench.vision.template``): an
  object pointing straight up has θ = 90°, one pointing right θ = 0°. Its direction vector in
  pixel coordinates is (cos θ, -sin θ).
* a ``ReferenceFrame`` built on an object's feature (u, v, θ) has its origin at (u, v), its
  y-axis along the object's axis (θ), and its x-axis the y-axis turned 90° clockwise as
  displayed; for θ = 90° that is x = +u and y = image up (-v). Frame coordinates are therefore
  an ordinary right-handed (x, y) plane as displayed, and angles in the frame are measured from
  its x-axis towards its y-axis: a direction parallel to the object's axis is at 90°.
  Relative to pixel coordinates, whose v points down, every such frame is mirrored (det = -1).
* ``ReferenceFrame.identity()`` stands for the paper's ξIp2 = ξId2 = 0 ("the action is
  represented in the image frames"): the image frame in this same convention, origin at the
  pixel origin and θ = 90°, so T = diag(1, -1, 1): points map to (u, -v) and image angles are
  unchanged. The raw pixel frame (T = I, y down) is not one of these frames: it has the other
  handedness, and angles measured in it would turn the other way.
* T = ``ReferenceFrame.matrix`` maps homogeneous image pixels to frame coordinates (the paper's
  T_Ii, "from {Ii} to {RIi}"), so x_image = T⁻¹ x_frame.
* ``EpipolarState`` takes F in the OpenCV convention x2ᵀ F x1 = 0, as
  ``workbench.vision.epipolar.fundamental_from_projections(P1, P2)`` returns it; the paper writes
  x1ᵀ F x2 = 0, i.e. its F is our Fᵀ, and F' = (T1⁻¹)ᵀ Fᵀ T2⁻¹ is in the paper's convention.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def wrap_deg(angle):
    """Angle(s) in degrees wrapped to (-180, 180]."""
    a = 180.0 - np.mod(180.0 - np.asarray(angle, float), 360.0)
    return float(a) if a.ndim == 0 else a


def _points(points, what: str = "points") -> tuple[np.ndarray, bool]:
    """(n, 2) float array of points and whether a single (2,) point was given."""
    a = np.asarray(points, float)
    if a.shape == (2,):
        return a[None], True
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"{what}: got shape {a.shape}, expected (2,) or (n, 2)")
    return a, False


@dataclass(frozen=True)
class ReferenceFrame:
    """A frame {R} on an object's image feature: origin (u, v) px, y-axis along the object's axis
    at ``theta_deg`` (counter-clockwise as displayed, from +u), x-axis that turned 90° clockwise
    as displayed. See the module docstring for the conventions."""

    u: float
    v: float
    theta_deg: float

    def __post_init__(self):
        for name in ("u", "v", "theta_deg"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"ReferenceFrame.{name}: got {value}, expected a finite number")
            object.__setattr__(self, name, value)

    @classmethod
    def identity(cls) -> "ReferenceFrame":
        """The image frame in the frames' convention: origin at pixel (0, 0), x = +u, y = -v
        (image up), i.e. T = diag(1, -1, 1); image angles are unchanged in it."""
        return cls(0.0, 0.0, 90.0)

    @classmethod
    def from_feature(cls, feature) -> "ReferenceFrame":
        """From an image feature [u, v, θ] (px, px, deg)."""
        values = np.asarray(feature, float).ravel()
        if values.shape != (3,):
            raise ValueError(f"feature: got {values.size} values, expected [u, v, theta_deg]")
        return cls(*values)

    @property
    def y_axis(self) -> np.ndarray:
        """Unit vector of the frame's y-axis (the object's axis) in pixel coordinates."""
        t = math.radians(self.theta_deg)
        return np.array([math.cos(t), -math.sin(t)])

    @property
    def x_axis(self) -> np.ndarray:
        """Unit vector of the frame's x-axis in pixel coordinates (y turned clockwise as displayed)."""
        t = math.radians(self.theta_deg)
        return np.array([math.sin(t), math.cos(t)])

    @property
    def matrix(self) -> np.ndarray:
        """T (3 x 3): homogeneous image pixels -> homogeneous frame coordinates."""
        R = np.vstack([self.x_axis, self.y_axis])  # rows: the frame's axes in pixels
        T = np.eye(3)
        T[:2, :2], T[:2, 2] = R, -R @ np.array([self.u, self.v])
        return T

    @property
    def inverse(self) -> np.ndarray:
        """T⁻¹ (3 x 3): homogeneous frame coordinates -> homogeneous image pixels."""
        R = np.vstack([self.x_axis, self.y_axis])
        Ti = np.eye(3)
        Ti[:2, :2], Ti[:2, 2] = R.T, [self.u, self.v]
        return Ti

    def to_frame(self, points) -> np.ndarray:
        """Image pixels (2,) or (n, 2) -> frame coordinates of the same shape."""
        p, single = _points(points)
        R = np.vstack([self.x_axis, self.y_axis])
        out = (p - [self.u, self.v]) @ R.T
        return out[0] if single else out

    def from_frame(self, points) -> np.ndarray:
        """Frame coordinates (2,) or (n, 2) -> image pixels of the same shape."""
        p, single = _points(points)
        R = np.vstack([self.x_axis, self.y_axis])
        out = p @ R + [self.u, self.v]
        return out[0] if single else out

    def angle_in_frame(self, theta_deg):
        """Image direction angle(s) (deg, as displayed) -> angle(s) in the frame, from its x-axis
        towards its y-axis, in (-180, 180]: the frame's own axis direction gives 90°."""
        return wrap_deg(np.asarray(theta_deg, float) - self.theta_deg + 90.0)

    def angle_from_frame(self, angle_deg):
        """Angle(s) in the frame (deg) -> image direction angle(s) as displayed, in (-180, 180]."""
        return wrap_deg(np.asarray(angle_deg, float) + self.theta_deg - 90.0)


@dataclass(frozen=True, eq=False)
class EpipolarState:
    """The positional state of object 1 in two views, [u1, v1, u2, v2] in frames {RI1} and {RI2},
    and its reduced form [u1, u2, v2] (the dynamical system's state); v1 is recovered from the
    epipolar constraint (eq. 11).

    ``F`` relates image 1 to image 2 in the OpenCV convention (x2ᵀ F x1 = 0 in pixels), as
    ``fundamental_from_projections(P1, P2)`` returns it. ``min_sin``: v1 is undefined, and
    ``complete`` refuses, where the sine of the angle between the epipolar line in image 1 and
    the y-axis (v-axis) of ``frame1`` is below it."""

    F: np.ndarray
    frame1: ReferenceFrame = field(default_factory=ReferenceFrame.identity)
    frame2: ReferenceFrame = field(default_factory=ReferenceFrame.identity)
    min_sin: float = 1e-6

    def __post_init__(self):
        F = np.array(self.F, float)
        if F.shape != (3, 3) or not np.all(np.isfinite(F)) or not np.any(F):
            raise ValueError(f"F: got shape {F.shape}, expected a finite, non-zero 3 x 3 matrix")
        F.setflags(write=False)
        object.__setattr__(self, "F", F)
        for name in ("frame1", "frame2"):
            if not isinstance(getattr(self, name), ReferenceFrame):
                raise ValueError(f"{name}: got {type(getattr(self, name)).__name__}, expected a ReferenceFrame")
        if not 0 <= self.min_sin < 1:
            raise ValueError(f"min_sin: got {self.min_sin}, expected 0 <= min_sin < 1")

    @property
    def F_prime(self) -> np.ndarray:
        """The paper's F' = (T1⁻¹)ᵀ F_paper T2⁻¹ with F_paper = Fᵀ: [u1, v1, 1] F' [u2, v2, 1]ᵀ = 0
        for frame coordinates (eq. 10)."""
        return self.frame1.inverse.T @ self.F.T @ self.frame2.inverse

    @staticmethod
    def _rows(a, width: int, what: str) -> tuple[np.ndarray, bool]:
        a = np.asarray(a, float)
        if a.shape == (width,):
            return a[None], True
        if a.ndim != 2 or a.shape[1] != width:
            raise ValueError(f"{what}: got shape {a.shape}, expected ({width},) or (n, {width})")
        return a, False

    def reduce(self, full) -> np.ndarray:
        """[u1, v1, u2, v2] (4,) or (n, 4) -> [u1, u2, v2] (3,) or (n, 3)."""
        a, single = self._rows(full, 4, "full state")
        out = a[:, [0, 2, 3]]
        return out[0] if single else out

    def complete(self, reduced) -> np.ndarray:
        """[u1, u2, v2] (3,) or (n, 3) -> [u1, v1, u2, v2] with v1 from the epipolar constraint
        (eq. 11). ValueError where v1 is undefined: the epipolar line of (u2, v2) in image 1 is
        parallel to frame 1's y-axis (v-axis), so it fixes u1 but not v1, or (u2, v2) is the
        epipole and gives no line at all."""
        a, single = self._rows(reduced, 3, "reduced state")
        x2 = np.c_[a[:, 1:3], np.ones(len(a))]
        Fp = self.F_prime
        line = x2 @ Fp.T  # (F' x2)ᵀ per row: a u1 + b v1 + c = 0 in frame 1
        b = line[:, 1]
        # |b| / hypot(a, b) is the sine of the angle between that line and frame 1's y-axis; the
        # second term catches the epipole, where the line vanishes to rounding error
        floor = 1e-12 * np.linalg.norm(Fp) * np.linalg.norm(x2, axis=1)
        bad = np.abs(b) <= self.min_sin * np.hypot(line[:, 0], b) + floor
        if bad.any():
            rows = np.flatnonzero(bad)
            where = "" if single else f" (rows {rows[:10].tolist()}{' ...' if len(rows) > 10 else ''})"
            raise ValueError(
                "v1 is undefined" + where + ": the epipolar line of (u2, v2) in image 1 is parallel to "
                "the v-axis (y-axis) of frame 1, or (u2, v2) is the epipole, so the epipolar constraint "
                "does not determine v1; choose frame 1 with its axis not along this epipolar line")
        v1 = -(line[:, 0] * a[:, 0] + line[:, 2]) / b
        out = np.c_[a[:, 0], v1, a[:, 1:3]]
        return out[0] if single else out

    def residual(self, full) -> np.ndarray:
        """Algebraic residual [u1, v1, 1] F' [u2, v2, 1]ᵀ per state (0 on the constraint)."""
        a, single = self._rows(full, 4, "full state")
        x1, x2 = np.c_[a[:, :2], np.ones(len(a))], np.c_[a[:, 2:], np.ones(len(a))]
        out = np.einsum("ni,ij,nj->n", x1, self.F_prime, x2)
        return out[0] if single else out

    def from_pixels(self, x1, x2) -> np.ndarray:
        """Pixel positions in image 1 and image 2 ((2,) or (n, 2) each) -> full state
        [u1, v1, u2, v2] in the two frames."""
        p1, s1 = _points(x1, "x1")
        p2, s2 = _points(x2, "x2")
        if len(p1) != len(p2):
            raise ValueError(f"x1, x2: got {len(p1)} and {len(p2)} points, expected the same number")
        out = np.c_[self.frame1.to_frame(p1), self.frame2.to_frame(p2)]
        return out[0] if s1 and s2 else out

    def to_pixels(self, full) -> tuple[np.ndarray, np.ndarray]:
        """Full state(s) -> (pixels in image 1, pixels in image 2), (2,) or (n, 2) each."""
        a, single = self._rows(full, 4, "full state")
        x1, x2 = self.frame1.from_frame(a[:, :2]), self.frame2.from_frame(a[:, 2:])
        return (x1[0], x2[0]) if single else (x1, x2)
