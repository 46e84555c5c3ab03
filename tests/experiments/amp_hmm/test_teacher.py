"""The AMP teachers' scripts: each skill label is one procedure for every part (section III.A), the
seeded variation shows in the motion numbers, and only as the documented optional steps."""

import dataclasses
from collections import Counter

import numpy as np
import pytest
from omegaconf import OmegaConf

from tests.conftest import make_config
from workbench.experiments.amp_hmm import parse
from workbench.experiments.amp_hmm.closed_loop import taught_procedures
from workbench.experiments.amp_hmm.teacher import AmpTeacher

CFG = make_config("experiment=amp_hmm")
PARTS = list(CFG.amp.order) + [CFG.evaluate.closed_loop_part]
AMP, CELL = OmegaConf.to_object(CFG.amp), OmegaConf.to_object(CFG.cell)
NO_OPTIONS = dataclasses.replace(AMP, **{f.name: 0.0 for f in dataclasses.fields(AMP) if f.name.startswith("p_")})
# the motions the optional steps add, per skill (amp.p_*: see the teacher)
OPTIONAL = {"grasp": Counter({5: 3, 1: 2}), "handover": Counter({3: 1, 1: 1}), "alignment": Counter({9: 2, 10: 2}),
            "insert1": Counter({1: 2}), "insert2": Counter({3: 1})}


def procedures(name: str, seed: int, no_options: bool = False) -> dict[str, list]:
    amp = NO_OPTIONS if no_options else AMP
    teacher = AmpTeacher(name, amp.parts[name], amp, CELL, np.random.default_rng(seed))
    teacher.mam_top = 30.0
    return taught_procedures(parse(teacher.script()))


BASE = {name: procedures(name, 0, no_options=True) for name in PARTS}
DEMOS = [(name, procedures(name, seed)) for seed in range(40) for name in PARTS]


@pytest.mark.parametrize("skill", ["grasp", "handover", "alignment", "insert1", "insert2"])
def test_each_skill_is_one_procedure_for_every_part(skill):
    base = {tuple(i.motion for i in p[skill]) for p in BASE.values() if skill in p}
    names = {tuple(i.name for i in p[skill]) for p in BASE.values() if skill in p}
    assert len(base) == 1 and len(names) == 1, base
    (base,) = base
    seen = set()
    for name, demo in DEMOS:
        if skill in demo:
            motions = [i.motion for i in demo[skill]]
            extra = Counter(motions) - Counter(base)
            assert not Counter(base) - Counter(motions), (name, motions, base)  # nothing of the procedure missing
            assert not extra - OPTIONAL[skill], (name, motions, base)  # only the optional steps added
            seen.add(tuple(motions))
    assert len(seen) > 1, f"{skill}: no variation visible in the motion numbers"


def test_who_does_what():
    for name, demo in DEMOS:
        if "insert1" in demo:  # the MJRM only: robot moves and its gripper
            assert {i.name for i in demo["insert1"]} == {"RobotMove", "IO"}, name
            assert {i.args["device"] for i in demo["insert1"] if i.name == "IO"} == {"manipulator"}, name
        if "insert2" in demo:  # the AEMM presses the part home under force control
            assert [i.args["axis"] for i in demo["insert2"] if i.name == "ForceControlAxis"] == [5], name
        if "handover" in demo:  # to the AEMM and back: the MJRM holds the part after it
            io = [(i.args["device"], i.args["state"]) for i in demo["handover"] if i.name == "IO"]
            assert io == [("aemm", True), ("manipulator", False), ("manipulator", True), ("aemm", False)], (name, io)


def test_the_welded_parts_are_rigid_unless_the_cell_says_otherwise():
    from workbench.experiments.amp_hmm.teacher import RIGID_WELDS, reshape_cell

    cell = OmegaConf.create(OmegaConf.to_container(CFG.cell))
    reshape_cell(cell, CFG.amp.parts["gear"])
    assert cell.parts.target.inertia_scale == cell.parts.basal.inertia_scale == RIGID_WELDS == 100.0
    cell.parts.basal.inertia_scale = 3.0
    reshape_cell(cell, CFG.amp.parts["gear"])
    assert cell.parts.basal.inertia_scale == 3.0 and cell.parts.target.kind == "hole"  # the gear-piece is a ring


def test_a_script_on_a_cell_without_the_amp_parts_is_refused_naming_the_cell():
    from workbench.errors import ConfigError
    from workbench.experiments.amp_hmm.demo import AmpDemo

    cfg = make_config("demo=amp", "cell=gantry", "demo.script=examples/modular_peg.amp")
    with pytest.raises(ConfigError, match=r"^cell: got cell 'gantry' without the parts target and basal: .*cell=modular"):
        AmpDemo.cell_config(cfg, 0)
