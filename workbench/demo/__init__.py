"""Demonstrators: scripted teachers that drive a cell through a skill.

``demonstrator(cfg, demo)`` gives the cell config demo ``demo`` runs on and a factory
``make(cell, rng, stem)`` of its teacher, whose ``run(tick, phase, emit)`` returns the demo's result.
"""

from ..errors import ConfigError
from .scripted import PHASES, DemoFailed, PickAndInsert

DEMOS = ("pick_insert", "amp", "precision")


def demonstrator(cfg, demo: int):
    if cfg.demo.name == "pick_insert":
        return cfg.cell, lambda cell, rng, stem: PickAndInsert(cell, cfg.demo, rng)
    if cfg.demo.name == "amp":
        from .amp_demo import AmpDemo

        return AmpDemo.cell_config(cfg, demo), lambda cell, rng, stem: AmpDemo(cell, cfg, rng, demo, stem)
    if cfg.demo.name == "precision" and cfg.demo.skill:
        from ..control.execute import SkillExecutor

        return cfg.cell, lambda cell, rng, stem: SkillExecutor(cell, cfg, rng, cfg.demo.skill)
    if cfg.demo.name == "precision":
        from .precision_teacher import PrecisionTeacher

        return cfg.cell, lambda cell, rng, stem: PrecisionTeacher(cell, cfg, rng, demo)
    raise ConfigError("demo.name", f"got {cfg.demo.name!r}, expected one of {', '.join(DEMOS)}")


__all__ = ["DEMOS", "PHASES", "DemoFailed", "PickAndInsert", "demonstrator"]
