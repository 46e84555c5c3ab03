"""Binding generated motion sequences to a skill's taught procedure: aligned, what does not align
listed, a sequence without a motion the skill needs refused; fine-tuning puts back what was left out."""

import pytest

from workbench.experiments.amp_hmm import parse
from workbench.experiments.amp_hmm.closed_loop import BindingError, bind, bound_scripts, taught_procedures

TAUGHT = parse("""@point above 0 0 50
@point seated 0 0 10
@skill insert2
AxisMove 5 -20
IO aemm on
IO manipulator off
RobotMove above
AxisMove 5 -30
ForceControlAxis 5 -40 0.2 6 speed=10
IO aemm off
AxisMove 5 0
""")
INSERT2 = taught_procedures(TAUGHT)["insert2"]  # motions 3 7 5 1 3 11 7 3


def test_a_sequence_as_taught_binds_every_instruction_in_order():
    b = bind("insert2", [3, 7, 5, 1, 3, 11, 7, 3], INSERT2)
    assert b.instructions == INSERT2 and not b.dropped and not b.left_out


def test_binding_refuses_an_insert2_without_force_control():
    with pytest.raises(BindingError, match=r"insert2: .*has no 11 \(ForceControlAxis\)"):
        bind("insert2", [1, 7, 3, 7, 5, 1, 1], INSERT2)


def test_what_does_not_align_is_listed_and_fine_tuning_puts_back_the_left_out():
    generated = [3, 7, 5, 1, 1, 11, 7, 3]  # a RobotMove where the AEMM's approach to the entry was taught
    b = bind("insert2", generated, INSERT2)
    assert [i.motion for i in b.instructions] == [3, 7, 5, 1, 11, 7, 3]
    assert b.dropped == [{"position": 4, "motion": 1}]
    assert b.left_out == [{"position": 4, "motion": 3, "instruction": "AxisMove 5 -30.0"}]
    assert b.finetuned(INSERT2) == INSERT2
    assert b.summary()["bound"] == [3, 7, 5, 1, 11, 7, 3]


def test_bound_scripts_keep_skill_labels_points_and_order():
    bindings, as_generated, finetuned = bound_scripts({"insert2": [3, 7, 5, 1, 11, 7, 3]}, TAUGHT)
    assert as_generated.motions == [3, 7, 5, 1, 11, 7, 3] and finetuned.motions == TAUGHT.motions
    assert {i.skill for i in as_generated} == {"insert2"} and set(as_generated.points) == {"above", "seated"}
    assert parse(finetuned.text()).motions == TAUGHT.motions
    assert bindings["insert2"].left_out[0]["instruction"] == "AxisMove 5 -30.0"


def test_only_the_essential_motions_are_required():
    essential = [3, 7, 11]  # evaluate.essential's insert2: the AEMM, its gripper, ForceControlAxis
    b = bind("insert2", [3, 7, 1, 3, 11, 7, 3], INSERT2, essential)  # no 5: left out, not refused
    assert [m["motion"] for m in b.left_out] == [5] and not b.dropped
    with pytest.raises(BindingError, match="has no 11"):
        bind("insert2", [3, 7, 5, 1, 3, 3, 7, 3], INSERT2, essential)
