"""Physics steps/s of a part built as one rigid body (a compound of its shapes: what the cell builds)
against the same shapes as a multibody with a fixed link per shape (how the cell built them before),
resting on a plate, measured in the same run; and the amp_hmm cell with its fixture clamped, the
clamped part's contact with the fixture's link left out (as the cell does) against kept.

    .venv/bin/python bench/part_bodies.py [--steps 3000]

Prints steps/s, contact points and the ratio per case.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import pybullet as p

sys.path.insert(0, str(Path(__file__).resolve().parent))

from record_throughput import compose_config  # noqa: E402
from workbench.cell import Cell  # noqa: E402
from workbench.cell.geometry import IDENTITY, BodySpec, create_body  # noqa: E402
from workbench.cell.parts import HoleConfig, hole  # noqa: E402


def linked_body(client: int, spec: BodySpec, position) -> int:
    """The baseline: shape 0 as the base, every further shape as a fixed link of its own."""
    first, rest = spec.shapes[0], spec.shapes[1:]
    share = spec.mass / len(spec.shapes)
    return p.createMultiBody(
        baseMass=share, baseCollisionShapeIndex=first.collision(client), baseVisualShapeIndex=-1,
        basePosition=position, linkMasses=[share] * len(rest),
        linkCollisionShapeIndices=[s.collision(client) for s in rest], linkVisualShapeIndices=[-1] * len(rest),
        linkPositions=[(0, 0, 0)] * len(rest), linkOrientations=[IDENTITY] * len(rest),
        linkInertialFramePositions=[(0, 0, 0)] * len(rest), linkInertialFrameOrientations=[IDENTITY] * len(rest),
        linkParentIndices=[0] * len(rest), linkJointTypes=[p.JOINT_FIXED] * len(rest),
        linkJointAxis=[(0, 0, 1)] * len(rest), physicsClientId=client)


def resting(build, steps: int) -> tuple[float, int]:
    """steps/s and contact points of a 24-segment hole part (the amp_hmm basal part) on a plate."""
    client = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9810, physicsClientId=client)
    p.setPhysicsEngineParameter(fixedTimeStep=1e-3, numSolverIterations=50, physicsClientId=client)
    plate = p.createCollisionShape(p.GEOM_BOX, halfExtents=(50, 50, 5), physicsClientId=client)
    p.createMultiBody(0, plate, basePosition=(0, 0, -5), physicsClientId=client)
    spec = hole("basal", HoleConfig(radius=4.0, clearance=0.1, depth=12.0, wall=6.0, chamfer=0.4, mass=0.05))
    build(client, spec, (0.0, 0.0, spec.extra["bottom_offset"] + 1e-3))
    for _ in range(200):
        p.stepSimulation(physicsClientId=client)
    t0 = time.perf_counter()
    for _ in range(steps):
        p.stepSimulation(physicsClientId=client)
    rate = steps / (time.perf_counter() - t0)
    contacts = len(p.getContactPoints(physicsClientId=client))
    p.disconnect(client)
    return rate, contacts


def clamped_cell(keep_contact: bool, steps: int) -> tuple[float, int]:
    """Cell steps/s of experiment=amp_hmm with the basal part clamped to the MAM's plate."""
    cfg = compose_config(["experiment=amp_hmm"])
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        cell.settle(0.1)
        for fixture in cell.fixtures.values():
            for name in fixture.clamp():
                if keep_contact:
                    p.setCollisionFilterPair(fixture.body, fixture.parts[name], fixture.link, -1, 1,
                                             physicsClientId=cell.client)
        cell.settle(0.05)
        t0 = time.perf_counter()
        for _ in range(steps):
            cell.step()
        rate = steps / (time.perf_counter() - t0)
        return rate, len(p.getContactPoints(physicsClientId=cell.client))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    args = parser.parse_args()
    cases = [("hole part resting on a plate", lambda: resting(linked_body, args.steps),
              lambda: resting(create_body, args.steps)),
             ("amp_hmm cell, basal part clamped", lambda: clamped_cell(True, args.steps),
              lambda: clamped_cell(False, args.steps))]
    for title, before, after in cases:
        (b, nb), (a, na) = before(), after()
        print(f"{title}: before {b:7.0f} steps/s ({nb} contacts), now {a:7.0f} steps/s ({na} contacts), "
              f"ratio {a / b:.2f}")


if __name__ == "__main__":
    main()
