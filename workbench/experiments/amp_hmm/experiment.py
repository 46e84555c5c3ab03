"""Seed 000 as an experiment: AMP demonstrations on the modular cell, left-to-right skill HMMs
against GMR/LWR, BLEU (also leaving one part out), the closed loop and their report."""

from __future__ import annotations

from workbench.experiment import Experiment, Protocol, TeleopKit, Verb
from workbench.experiments.amp_hmm.config import (
    AmpCellFields,
    AmpDemoConfig,
    AmpEvaluateConfig,
    AmpLearnConfig,
    AmpScriptConfig,
)


class AmpHmm(Experiment):
    name = "amp_hmm"
    demo = "amp"
    summary = "seed 000: AMP demonstrations, skill HMMs vs GMR/LWR, BLEU, closed loop"
    config = {"cell": (AmpCellFields,), "demo": (AmpScriptConfig,), "learn": (AmpLearnConfig,),
              "evaluate": (AmpEvaluateConfig,), "amp": (AmpDemoConfig,)}
    workflow_module = "workbench.experiments.amp_hmm.workflow"
    conf_presets = ("amp_hmm",)

    def verbs(self):
        return {"run-script": Verb("workbench.apps.record", "execute an AMP script file on a cell and record it "
                                   "(e.g. cell=modular)", ("demo=amp", "demos=1", "name=run_script"), "demo.script")}

    def protocols(self):
        # quick: parts 1, 4, 5 demonstrate all five skills (grasp, handover, alignment, insert1;
        # insert2 twice); one closed-loop seed. full: the 13 parts, 10 closed-loop seeds (the defaults)
        return (Protocol("amp_hmm", quick={"record": ("demos=3", "amp.order=[part01,part04,part05]"),
                                           "evaluate": ("evaluate.closed_loop_seeds=1",), "report": ("keyframes=2",)},
                         cost=4.0),)  # quick: ~240 s

    def topics(self):
        from workbench.experiments.amp_hmm.topics import TOPICS  # deferred: rerun, for the recorders

        return TOPICS

    def teacher(self, cfg, demo: int):
        from workbench.experiments.amp_hmm.demo import AmpDemo  # deferred: the simulator, not the learners (~3 s)

        return AmpDemo.teacher(cfg, demo)

    def learn(self, run_dir, job):
        return self.workflow().learn_run(run_dir, job)

    def evaluate(self, run_dir, job):
        return self.workflow().evaluate_run(run_dir, job)

    def report_sections(self):
        return (self.workflow().amp_section,)

    def sweep_sections(self):
        return (self.workflow().sweep_blocks,)

    def teleop(self):
        """The modular cell's teach pendant: its keys, skill labels, AMP axes and IO, labels panel."""
        op = self.workflow().PendantOperator
        return TeleopKit(kind="modular", operator=self.workflow().pendant, keys=op.KEYS, skills=op.SKILLS, layout=op.LAYOUT,
                         panel=op.PANEL)
