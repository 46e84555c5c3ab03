"""The two-view image features of seed 001's state (section III.B): objects 1 and 2 tracked in
image 1 (side view) and image 2 (mid view), as the variables Ip1, Id1, Ip2, Id2.

Object 1's feature is its lower end (the sleeve's, the needle's tip), object 2's its upper end
(the cavity's, the sleeve's top once it is the module): the end face's centre, the same object point
in both views whatever their elevation, so the state's positions obey the epipolar constraint (10).
In a level view that is the silhouette's end; a view from above sees the end's rim as half an ellipse
below (or above) the centre, and where it is ``RIM_PX`` deep or more the centre is fitted
(``point="centre"`` of ``workbench.vision.features.extract``). A thin object (under ``THIN_PX``: the
needle, 16 px wide) keeps its silhouette's end: its rim is too small to fit under the blur. The trackers start where the
calibrated cameras project the objects' nominal poses.
"""

from __future__ import annotations

import numpy as np

from workbench.vision.features import Tracker, end_geometry, ground_truth

ENDS = ("bottom", "top")  # object 1, object 2
THIN_PX = 30.0  # px: objects narrower than this are thin (fewer end edge points)
RIM_PX = 2.0  # px: an end whose rim ellipse is at least this deep in a view is found by its centre


def truth(camera, part, end: str):
    """The feature ``tracker`` measures, from the part's pose (``features.ground_truth``): the end
    face's centre where the view sees the end's rim as an ellipse at least ``RIM_PX`` deep (a view
    from above, a tilted part), else the silhouette's end (in a level view the same point, within
    the ellipse's depth)."""
    centre = ground_truth(camera, part, end, point="centre")
    deep = np.hypot(*np.subtract(centre.end_point, (centre.u, centre.v))) >= RIM_PX and centre.width >= THIN_PX
    return centre if deep else ground_truth(camera, part, end)
def tracker(camera, part, end: str) -> Tracker:
    """A tracker of a part's end, its ROI holding the end, its sides and some background, started at
    the projection of the part's pose; a thin object (a needle) uses more of its end edge."""
    gt = truth(camera, part, end)
    width = max(gt.width, 8.0)
    radii = [r for _, r in end_geometry(part, end)[2]]  # the end face's rim first (a chamfer's is smaller)
    if gt.silhouette is not None:
        options = {"point": "centre", "rim_ratio": radii[0] / max(radii), "end_span": 0.8}
    else:
        options = {"min_points": 5, "end_span": 0.8} if width < THIN_PX else {}
    return Tracker(end, (int(1.15 * width + 24), int(min(1.2 * width + 40, camera.height))),
                   start=gt.end_point, margin=6, **options)


class TwoViews:
    def __init__(self, cameras):
        if len(cameras) != 2:
            raise ValueError(f"TwoViews: got {len(cameras)} cameras, expected image 1 and image 2")
        self.cameras = list(cameras)
        self.trackers: list[list[Tracker]] = []

    def start(self, part1, part2) -> None:
        """Track ``part1`` (its bottom end) and ``part2`` (its top end) from their current poses."""
        self.trackers = [[tracker(cam, part, end) for part, end in zip((part1, part2), ENDS)] for cam in self.cameras]

    def read(self, images) -> dict | None:
        """{Ip1: [u, v in image 1, u, v in image 2], Id1: [θ in image 1, θ in image 2], Ip2, Id2},
        or None when an object is lost in a view."""
        for trackers in self.trackers:  # each ROI reaches half way to the other object's end
            upper, lower = trackers
            half = (lower.centre[1] - upper.centre[1]) / 2
            for t in trackers:
                t.margin = int(np.clip(half, 3, t.size[1] // 3))
        features = [[t.update(image) for t in trackers] for image, trackers in zip(images, self.trackers)]
        if any(f is None for view in features for f in view):
            return None
        out = {}
        for k in (0, 1):
            out[f"Ip{k + 1}"] = [c for view in features for c in (view[k].u, view[k].v)]
            out[f"Id{k + 1}"] = [view[k].theta for view in features]
        return out

    def expect(self, obj: int, motion) -> None:
        """Move object ``obj``'s (1 or 2) ROIs by the image motion Δ[u1, v1, u2, v2] px that a
        commanded move will cause (the controllers' ``image_motion``), so that a step larger than
        the ROIs' margins does not lose it."""
        motion = np.asarray(motion, float).reshape(2, 2)
        for trackers, (du, dv) in zip(self.trackers, motion):
            t = trackers[obj - 1]
            t.centre = (t.centre[0] + du, t.centre[1] + dv)

    def truth(self, part1, part2) -> dict:
        """The same variables from the parts' poses (``features.ground_truth``)."""
        feats = [[truth(cam, part, end) for part, end in zip((part1, part2), ENDS)] for cam in self.cameras]
        return {**{f"Ip{k + 1}": [c for view in feats for c in (view[k].u, view[k].v)] for k in (0, 1)},
                **{f"Id{k + 1}": [view[k].theta for view in feats] for k in (0, 1)}}
