"""Seed 001's scripted teacher (Algorithm 1) on the real simulator: the coil-cylinder demonstration."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.cell import Cell


@pytest.mark.slow  # a whole coil-cylinder demonstration: ~15-30 s
def test_coil_demonstration_avoids_the_cantilever(config):
    """Section VII.C: the teacher brings the coil down beside the bracket, in under the cantilever
    and inserts it over the magnet, touching neither the cantilever nor its post."""
    import pybullet as p

    from workbench.experiments.precision.teacher import PrecisionTeacher

    cfg = config("experiment=precision_coil")
    with Cell(cfg.physics, cfg.cell, seed=0) as cell:
        teacher = PrecisionTeacher(cell, cfg, np.random.default_rng([0, 0, 1]), 0)
        movers = [cell.parts["coil"].body, cell.manipulators["m1"].body]
        obstacles = [cell.parts[n].body for n in ("cantilever", "post")]
        touched = []

        def tick():
            cell.step()
            if cell.step_count % 20 == 0:
                touched.extend(1 for a in movers for b in obstacles
                               if p.getContactPoints(a, b, physicsClientId=cell.client))

        result = teacher.run(tick, lambda name: None, lambda *a: None)
        assert result["inserted"], result
        assert not touched
        coil, magnet = cell.parts["coil"], cell.parts["magnet"]
        assert np.linalg.norm(np.subtract(coil.pose()[0][:2], magnet.pose()[0][:2])) < 0.03  # over the magnet
        assert coil.pose()[0][2] < magnet.top  # covering it
