"""Seed 001's library of action classes (section III): the teacher's selective attention on the
system variables selects the class of a skill segment (Fig. 2b), and an action instance is a class
plus the parameters learned from the segment's demonstrations."""

from __future__ import annotations

# the system variables of section III.B, as recorded on /demo/state
VARIABLES = {
    "Ip1": "positional image feature of object 1: end midpoint [u, v] in image 1, then in image 2 (px)",
    "Id1": "directional image feature of object 1: axis angle in image 1 and image 2 (deg)",
    "Ip2": "positional image feature of object 2 (px)",
    "Id2": "directional image feature of object 2 (deg)",
    "m": "position [x, y, z] of the active manipulator (m)",
    "f": "force [fx, fy, fz] of the 3-D force sensor, in world axes (N)",
    "grip": "the active gripper closed (1) or open (0)",
    "glue": "glue volume dispensed (nl)",
}
IMAGE = ("Ip1", "Id1", "Ip2", "Id2")
CLASSES = {
    "image_feature_guided": "image feature guided motion: {Ip, Id} selected (section V)",
    "force_constrained": "force constrained motion: {m, f} selected (section VI)",
    "grip": "gripping: {grip} selected",
    "glue": "glue dispensing: {glue} selected",
}
# the attention an execution of each class records (Algorithm 2 reads what Algorithm 1 attended)
ATTENTION = {"image_feature_guided": IMAGE, "force_constrained": ("m", "f"), "grip": ("grip",), "glue": ("glue",)}


def action_class(attention) -> str:
    """The action class a set of attended variables selects; other sets are invalid (Fig. 2b)."""
    chosen = set(attention)
    unknown = chosen - set(VARIABLES)
    if unknown:
        raise ValueError(f"attention: unknown variables {sorted(unknown)}, expected some of {list(VARIABLES)}")
    if chosen == {"m", "f"}:
        return "force_constrained"
    if chosen == {"grip"}:
        return "grip"
    if chosen == {"glue"}:
        return "glue"
    if chosen <= set(IMAGE) and chosen & {"Ip1", "Ip2"} and chosen & {"Id1", "Id2"}:
        return "image_feature_guided"
    raise ValueError(f"attention {sorted(chosen)} selects no action class: expected {{Ip, Id}} (image feature "
                     "guided motion), {m, f} (force constrained motion), {grip} or {glue}")
