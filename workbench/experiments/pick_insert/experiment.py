"""The smallest experiment, and the worked example of README's "Add an experiment": a scripted
pick-and-insert on the gantry cell, its `demo` keys and one report section."""

from __future__ import annotations

from workbench.experiment import Experiment, Protocol
from workbench.experiments.pick_insert.config import PickInsertConfig
from workbench.experiments.pick_insert.teacher import PickAndInsert


class PickInsert(Experiment):
    name = "pick_insert"
    demo = "pick_insert"
    summary = "scripted pick-and-insert of a peg on the gantry cell"
    config = {"demo": (PickInsertConfig,)}
    conf_presets = ("pick_insert",)

    def teacher(self, cfg, demo: int):
        return cfg.cell, lambda cell, rng, stem: PickAndInsert(cell, cfg.demo, rng)

    def protocols(self):
        return (Protocol("pick_insert", stages=("record", "report"), quick={"record": ("demos=2",)}),)

    def report_sections(self):
        from workbench.experiments.pick_insert.report import insertion_section  # deferred: matplotlib

        return (insertion_section,)
