"""Seed 001 as an experiment (presets precision_align, precision_coil, insertion_stiffness): Algorithm 1
demonstrations on the precision cell, action instances (SEDS + coupled GMR), Algorithm 2 executions
(Table I), the insertion study (Table II) and their report."""

from __future__ import annotations

from workbench.experiment import Experiment, Protocol, TeleopKit
from workbench.experiments.precision.config import (
    PrecisionDemoConfig,
    PrecisionEvaluateConfig,
    PrecisionLearnConfig,
    PrecisionSkillConfig,
)


class Precision(Experiment):
    name = "precision"
    demo = "precision"
    summary = "seed 001: Algorithm 1 demonstrations, SEDS + coupled GMR actions, Table I, Table II"
    config = {"demo": (PrecisionSkillConfig,), "learn": (PrecisionLearnConfig,),
              "evaluate": (PrecisionEvaluateConfig,), "precision": (PrecisionDemoConfig,)}
    workflow_module = "workbench.experiments.precision.workflow"
    conf_presets = ("precision_align", "precision_align_fine", "precision_coil", "insertion_stiffness")

    def protocols(self):
        # full: the presets' defaults (14 sleeve-cavity demos, 3 executions; 4 coil demos; 10
        # insertion demos, attitudes A-E x 3 methods); quick: 2 demos each (sleeve-cavity: the pose
        # alignment only, Table I's stage), 1 execution, attitude B
        return (
            Protocol("precision_align", quick={"record": ("demos=2", "precision.full_demos=0"),
                                               "evaluate": ("evaluate.executions=1",), "report": ("keyframes=2",)},
                     cost=2.0),  # quick: ~100 s (as pick_insert's ~65 s: cost 1)
            Protocol("precision_coil", stages=("record", "learn", "report"),
                     quick={"record": ("demos=2", "precision.full_demos=2"), "report": ("keyframes=2",)},
                     cost=2.0),  # ~125 s
            Protocol("insertion_stiffness", quick={"record": ("demos=2", "precision.full_demos=2"),
                                                   "evaluate": ("evaluate.attitudes=[B]",),
                                                   "report": ("keyframes=2",)},
                     cost=4.0),  # ~240 s: 3 compliant insertions of ~48 s
        )

    def topics(self):
        from workbench.experiments.precision.topics import TOPICS  # deferred: rerun, for the recorders

        return TOPICS

    def teacher(self, cfg, demo: int):
        if cfg.demo.skill:
            return self.workflow().executor_teacher(cfg)
        from workbench.experiments.precision.teacher import PrecisionTeacher  # deferred: not the learners (~5 s)

        return cfg.cell, lambda cell, rng, stem: PrecisionTeacher(cell, cfg, rng, demo)

    def learn(self, run_dir, job):
        return self.workflow().learn_skill(run_dir, job)

    def evaluate(self, run_dir, job):
        return self.workflow().evaluate_run(run_dir, job)

    def report_sections(self):
        return (self.workflow().precision_section,)

    def sweep_sections(self):
        return (self.workflow().sweep_blocks, self.workflow().insertion_sweep_blocks)

    def report_files(self, run_dirs, out_dir):
        self.workflow().insertion_csv(run_dirs, out_dir)

    def teleop(self):
        """The precision cell's console (Algorithm 1): attention keys 1-8 / 0 and their panel."""
        op = self.workflow().PrecisionOperator
        return TeleopKit(kind="precision", operator=self.workflow().console_operator, prepare=self.workflow().start_pose, keys=op.KEYS,
                         attention=op.ATTENTION, panel=op.PANEL, strip=op.STRIP)
