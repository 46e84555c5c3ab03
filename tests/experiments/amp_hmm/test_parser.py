"""AMP scripts: Table 1's motion numbers, the parser's errors, and properties over any text."""

import json
from dataclasses import replace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from workbench.experiments.amp_hmm import SPECS, Instruction, Script, ScriptError, parse
from workbench.experiments.amp_hmm.language import AXIS_MOTION, IMAGE_PROGRAMS, IO_MOTION, LIGHTS
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.record.topics import spec_for

ALL = """# every instruction once
RobotMove tray_above speed=200
AxisMove 2 1.5
AxisMove 5 -12.5
AxisMove 7 30
IO manipulator on
IO fixture off
IO aemm on
LightSource lower 0.4   # basal part
ImageProcessing pose_error
AdjustWithResult
ForceControlAxis 6 -4.0 0.5 2.0
RobotAdjusting
@point tray_above -260 0 120
"""


def test_motion_numbers_follow_table_1():
    assert parse(ALL).motions == [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]


def test_arguments_are_typed_and_named():
    script = parse(ALL, source="all.amp")
    first, force = script.instructions[0], script.instructions[-2]
    assert first.args == {"point": "tray_above", "speed": 200.0} and first.line == 2
    assert force.args == {"axis": 6, "position": -4.0, "force_min": 0.5, "force_max": 2.0, "speed": None}
    assert parse("AxisMove position=3 axis=1").instructions[0].args["axis"] == 1
    assert script.source == "all.amp" and len(script) == 12


@pytest.mark.parametrize("line, col, expected", [
    ("RobotMov home", 1, "did you mean RobotMove?"),
    ("AxisMove 8 1.0", 10, "axis: an axis number"),
    ("AxisMove 1", 12, "position: a number"),
    ("AxisMove 1 fast", 12, "position: a number"),
    ("AxisMove 1 nan", 12, "position: a number"),
    ("AxisMove 1 2 3", 14, "end of line"),
    ("AxisMove 1 2 speed=0", 20, "speed: a number > 0"),
    ("AxisMove 1 2 axis=3", 14, "axis given once"),
    ("AxisMove 1 2 sped=3", 14, "an argument of AxisMove"),
    ("IO gripper on", 4, "device: one of manipulator"),
    ("IO fixture maybe", 12, "state: on or off"),
    ("LightSource upper -1", 19, "intensity: a number >= 0"),
    ("ImageProcessing blobs", 17, "program: one of tray_pose, pose_error"),
    ("ForceControlAxis 6 1 3 2", 1, "force_min <= force_max"),
    ("RobotMove 3d-point", 11, "point: a name"),
])
def test_errors_name_line_column_and_what_was_expected(line, col, expected):
    with pytest.raises(ScriptError) as err:
        parse(f"# header\n{line}\n", source="bad.amp", taught=["home"])
    e = err.value
    assert (e.source, e.line, e.col) == ("bad.amp", 2, col) and expected in e.expected
    assert str(e).startswith(f"bad.amp:2:{col}: expected ")


def test_a_move_to_a_point_nothing_defines_is_an_error_at_its_name():
    """A RobotMove's point must be an @point line's (anywhere in the script) or a taught one."""
    with pytest.raises(ScriptError) as err:
        parse("@point tray_above -260 0 120\nRobotMove tray_abov speed=200\nRobotMove nowhere\n", source="x.amp")
    assert [(e.line, e.col) for e in err.value.errors] == [(2, 11), (3, 11)]
    assert "did you mean tray_above?" in err.value.errors[0].expected and "one of tray_above" in str(err.value)
    assert parse("RobotMove later\n@point later 0 0 10\n").points["later"].xyz == (0.0, 0.0, 10.0)
    assert parse("RobotMove home\n", taught=["home"]).instructions[0].args["point"] == "home"


def test_every_malformed_line_is_reported():
    with pytest.raises(ScriptError) as err:
        parse("AxisMove 9 1\nRobotMove home\nIO fixture maybe\n\nFoo\n", taught=["home"])
    assert [p.line for p in err.value.errors] == [1, 3, 5]
    assert err.value.line == 1


def _parses_or_fails_with_a_structured_error(text):
    try:
        script = parse(text, source="fuzz")
    except ScriptError as e:
        lines = text.splitlines()
        assert e.errors and all(1 <= p.line <= len(lines) and p.col >= 1 and p.expected for p in e.errors)
        assert [p.line for p in e.errors] == sorted({p.line for p in e.errors})  # one per line
    else:
        assert isinstance(script, Script) and all(i.name in SPECS for i in script)


@settings(max_examples=300, deadline=None)
@given(st.text())
def test_any_text_parses_or_fails_with_a_structured_error(text):
    _parses_or_fails_with_a_structured_error(text)


def _instructions():
    num = st.floats(-500, 500, allow_nan=False).map(lambda v: round(v, 3))
    pos = st.floats(0.001, 500, allow_nan=False).map(lambda v: round(v, 3))
    point = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True)
    return st.one_of(
        st.builds(lambda p, s: Instruction("RobotMove", {"point": p, "speed": s}), point, st.none() | pos),
        st.builds(lambda a, x, s: Instruction("AxisMove", {"axis": a, "position": x, "speed": s}),
                  st.sampled_from(sorted(AXIS_MOTION)), num, st.none() | pos),
        st.builds(lambda d, on: Instruction("IO", {"device": d, "state": on}), st.sampled_from(sorted(IO_MOTION)),
                  st.booleans()),
        st.builds(lambda l, i: Instruction("LightSource", {"light": l, "intensity": i}), st.sampled_from(LIGHTS), pos),
        st.builds(lambda p: Instruction("ImageProcessing", {"program": p}), st.sampled_from(IMAGE_PROGRAMS)),
        st.just(Instruction("AdjustWithResult", {})),
        st.builds(lambda a, x, lo, d: Instruction("ForceControlAxis", {"axis": a, "position": x, "force_min": lo,
                                                                       "force_max": round(lo + d, 3), "speed": None}),
                  st.sampled_from(sorted(AXIS_MOTION)), num, pos, pos),
        st.just(Instruction("RobotAdjusting", {})),
    )


@settings(max_examples=200, deadline=None)
@given(st.lists(_instructions(), max_size=20))
def test_scripts_round_trip_through_text(instructions):
    script = Script(tuple(instructions))
    again = parse(script.text(), taught=[i.args["point"] for i in instructions if i.name == "RobotMove"])
    assert [(i.name, i.args) for i in again] == [(i.name, i.args) for i in instructions]
    assert again.motions == script.motions


LABELLED = """@part part03
@skill grasp   # directives label every following instruction
RobotMove tray_above
IO manipulator on
@skill -
LightSource upper 0.5
@part gear
@skill insert1
ForceControlAxis 6 -4.0 0.5 2.0
@point tray_above -260 0 120
"""


def test_directives_label_the_instructions_that_follow():
    script = parse(LABELLED)
    assert [(i.part, i.skill) for i in script] == [("part03", "grasp"), ("part03", "grasp"), ("part03", ""),
                                                   ("gear", "insert1")]
    assert [i.line for i in script] == [3, 4, 6, 9] and script.motions == [1, 5, 8, 11]
    assert parse(script.text()).text() == script.text()
    assert [(i.part, i.skill) for i in parse(ALL)] == [("", "")] * 12


@pytest.mark.parametrize("line, col, expected", [
    ("@skil grasp", 1, "a directive, one of @part, @skill (did you mean @skill?)"),
    ("@ grasp", 1, "a directive"),
    ("@skill grab", 8, "skill: one of grasp, handover, alignment, insert1, insert2, or - (none) (did you mean grasp?)"),
    ("@skill", 8, "skill: one of grasp"),
    ("@part   # no name", 7, "part: a name"),
    ("@part 3rd", 7, "part: a name (letters, digits, _)"),
    ("@part gear extra", 12, "end of line (@part <name>)"),
])
def test_malformed_directives_name_line_column_and_what_was_expected(line, col, expected):
    with pytest.raises(ScriptError) as err:
        parse(f"RobotMove home\n{line}\nRobotMove home\n", source="bad.amp", taught=["home"])
    e = err.value
    assert (e.source, e.line, e.col) == ("bad.amp", 2, col) and expected in e.expected
    assert str(e).startswith(f"bad.amp:2:{col}: expected ") and len(e.errors) == 1


# text made of script-like words, so directives and instructions (good and bad) are common
WORDS = st.sampled_from(["@part", "@skill", "@point", "vision", "world", "@", "@parts", "grasp", "insert2", "-",
                         "gear", "3x", "RobotMove",
                         "home", "IO", "fixture", "on", "AxisMove", "5", "1.5", "speed=2", "#", " ", "\t", "\n"])


@settings(max_examples=300, deadline=None)
@given(st.lists(WORDS, max_size=30).map(" ".join))
def test_script_like_text_parses_or_fails_with_a_structured_error(text):
    _parses_or_fails_with_a_structured_error(text)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(_instructions(), st.sampled_from(("",) + SKILLS),
                          st.sampled_from(["", "part03", "gear", "_p1"])), max_size=20))
def test_labelled_scripts_round_trip_through_text(labelled):
    instructions = [replace(i, skill=s, part=p) for i, s, p in labelled]
    script = Script(tuple(instructions))
    again = parse(script.text(), taught=[i.args["point"] for i in instructions if i.name == "RobotMove"])
    key = lambda i: (i.name, i.args, i.skill, i.part)  # noqa: E731 - equal up to line numbers
    assert list(map(key, again)) == list(map(key, instructions))
    assert again.text() == script.text()
    labels = [("", "")] + [(i.part, i.skill) for i in instructions]
    changes = sum(a[k] != b[k] for a, b in zip(labels, labels[1:]) for k in (0, 1))
    assert script.text().count("@") == changes  # a directive exactly where a label changes


def test_executed_instruction_message_has_the_topic_fields():
    kind = spec_for("/amp/instruction").kind
    ins = parse(LABELLED, source="part03.amp").instructions[0]
    msg = ins.message(0, "part03.amp", 1.0, 2.5, result={"x_m": 0.01})
    assert list(msg) == list(kind.json_schema["required"]) == list(kind.FIELDS)
    assert msg["motion"] == 1 and (msg["skill"], msg["part"], msg["line"]) == ("grasp", "part03", 3)
    assert json.loads(json.dumps(msg)) == msg
    assert kind.rows(msg) == {"index": 0.0, "line": 3.0, "motion": 1.0, "start": 1.0, "end": 2.5, "ok": 1.0,
                              "result.x_m": 0.01}
    with pytest.raises(ValueError, match="outcome: got 'done', expected one of ok, failed, timeout"):
        ins.message(0, "x", 0, 1, outcome="done")


def test_points_are_defined_once_with_a_frame():
    script = parse("@point tray_above -260 0 120\n@point grip 0 0 33 15 vision\nRobotMove grip speed=30\n")
    assert script.points["tray_above"].xyz == (-260.0, 0.0, 120.0) and script.points["tray_above"].frame == "world"
    assert script.points["grip"].yaw == 15.0 and script.points["grip"].frame == "vision"
    assert parse(script.text()).points == script.points


@pytest.mark.parametrize("line, col, expected", [
    ("@point", 8, "point name: a name"),
    ("@point 1x 1 2 3", 8, "point name: a name"),
    ("@point a 1 2", 14, "z: a number"),
    ("@point a 1 2 x", 14, "z: a number"),
    ("@point a 1 2 3 4 5", 18, "world, vision or end of line"),
    ("@point a 1 2 3 vision 4", 23, "end of line"),
])
def test_malformed_points_name_line_column_and_what_was_expected(line, col, expected):
    with pytest.raises(ScriptError) as err:
        parse(line, source="p.amp")
    assert (err.value.line, err.value.col) == (1, col) and err.value.expected.startswith(expected), str(err.value)


def test_a_point_defined_twice_is_an_error():
    with pytest.raises(ScriptError) as err:
        parse("@point a 1 2 3\n@point a 3 4 5\n", source="p.amp")
    assert str(err.value) == "p.amp:2:8: expected a new point name ('a' is defined on line 1)"
