"""The pick-and-insert experiment's additions to the topic table: no topics of its own, the
fields its teacher adds to the ``demo_end`` event (entry point ``workbench.topics``: ``pick_insert``;
see ``workbench.record.topics``)."""

from __future__ import annotations

from workbench.record.topics import TopicSpec, field

TOPICS: tuple[TopicSpec, ...] = ()

# teacher.PickAndInsert.run's result
EVENT_FIELDS = {
    "inserted": field("boolean", "seated 90 % of the hole's depth"),
    "depth_m": field("number", "insertion depth (m)"),
    "lateral_error_m": field("number", "lateral error (m)"),
    "contact_force_n": field("number", "pick_insert: peak contact force while inserting (N)"),
    "start_xy_m": field("array:number", "pick_insert: the peg's start position (m)"),
    "start_yaw_deg": field("number", "pick_insert: the peg's start yaw (deg)"),
}
