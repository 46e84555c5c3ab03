"""The pick-and-insert teacher's keys of `demo`."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PickInsertConfig:
    """`demo` keys of the pick-and-insert teacher (`demo=pick_insert`)."""

    manipulator: str = "gantry"
    part: str = "peg"  # the part that is carried
    target: str = "hole"  # the part it is inserted into
    # seeded variation of the part's start pose: uniform half-ranges around its nominal pose
    start_jitter_xy: float = 15.0  # mm
    start_jitter_yaw: float = 20.0  # deg
    align_error_std: float = 0.15  # mm, demonstrator's lateral error at the hole
    safe_height: float = 70.0  # mm above the table for carrying
    approach_clearance: float = 15.0  # mm above a part before descending
    grip_depth: float = 8.0  # mm below the part top where the fingers close (< finger length / 2)
    insert_speed: float = 5.0  # mm/s
    insert_force: float = 3.0  # N, contact force that ends the insertion
    phase_timeout: float = 10.0  # s, a phase that runs longer fails the demo
