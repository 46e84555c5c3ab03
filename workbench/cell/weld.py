"""Hold a part to a link at their current relative pose: the grasp of a gripper, the clamp of a
fixture. A fixed constraint, stiff enough for insertion loads."""

from __future__ import annotations

import pybullet as p

MAX_FORCE = 1e7  # mN


def weld(client: int, body: int, link: int, part: int) -> int:
    """A fixed constraint holding ``part`` (its base) to ``link`` of ``body`` (-1: its base); returns its id."""
    frame = p.getBasePositionAndOrientation(body, physicsClientId=client) if link < 0 else \
        p.getLinkState(body, link, computeForwardKinematics=1, physicsClientId=client)[4:6]
    part_pos, part_orn = p.getBasePositionAndOrientation(part, physicsClientId=client)
    inv_pos, inv_orn = p.invertTransform(*frame)
    rel_pos, rel_orn = p.multiplyTransforms(inv_pos, inv_orn, part_pos, part_orn)
    constraint = p.createConstraint(body, link, part, -1, p.JOINT_FIXED, (0, 0, 0),
                                    parentFramePosition=rel_pos, childFramePosition=(0, 0, 0),
                                    parentFrameOrientation=rel_orn, childFrameOrientation=(0, 0, 0, 1),
                                    physicsClientId=client)
    p.changeConstraint(constraint, maxForce=MAX_FORCE, physicsClientId=client)
    return constraint
