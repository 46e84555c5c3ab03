"""Plain-text AMP scripts: one instruction a line, `#` comments, positional or name=value arguments;
`@part <name>` and `@skill <name>` label every following instruction (until the next one; `-`
clears); `@point <name> <x> <y> <z> [<yaw>] [world|vision]` defines a robot point (mm, deg).

    @point tray_above -260 0 120
    @part part03
    @skill grasp
    RobotMove tray_above speed=200
    AxisMove 5 -12.5
    IO manipulator on
    @skill insert1
    ForceControlAxis 6 -4.0 0.5 2.0

Every malformed line is reported as ``source:line:col: expected ...``; ``parse`` raises one
``ScriptError`` that carries the first error's fields and all of them in ``.errors``.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

from workbench.errors import WorkbenchError
from workbench.experiments.amp_hmm.config import SKILLS
from workbench.experiments.amp_hmm.language import (
    AXIS_MOTION,
    CLEAR,
    DIRECTIVES,
    FRAMES,
    SPECS,
    Instruction,
    Param,
    Point,
    Script,
)

INT = re.compile(r"[+-]?\d+\Z")
FLOAT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?\Z")
NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
TOKEN = re.compile(r"\S+")


@dataclass(frozen=True)
class Problem:
    source: str
    line: int  # 1-based
    col: int  # 1-based
    expected: str

    def __str__(self) -> str:
        return f"{self.source}:{self.line}:{self.col}: expected {self.expected}"


class ScriptError(WorkbenchError, ValueError):
    """A malformed script; ``.source``, ``.line``, ``.col``, ``.expected`` of the first problem,
    ``.errors`` all of them (one per malformed line)."""

    def __init__(self, errors: list[Problem]):
        super().__init__("\n".join(map(str, errors)))
        first = errors[0]
        self.source, self.line, self.col, self.expected = first.source, first.line, first.col, first.expected
        self.errors = errors


class _LineError(Exception):
    def __init__(self, col: int, expected: str):
        self.col, self.expected = col, expected


def _value(param: Param, text: str, col: int):
    if param.type == "int":
        if not INT.match(text):
            raise _LineError(col, f"{param.name}: {param.describe()}")
        value = int(text)
        if param.name == "axis" and value not in AXIS_MOTION:
            raise _LineError(col, f"axis: an axis number, one of {', '.join(map(str, sorted(AXIS_MOTION)))}")
        return value
    if param.type == "float":
        if not FLOAT.match(text) or not math.isfinite(float(text)):
            raise _LineError(col, f"{param.name}: {param.describe()}")
        value = float(text)
        if param.name in ("speed", "intensity") and value < 0 or param.name == "speed" and value == 0:
            raise _LineError(col, f"{param.name}: a number {'> 0' if param.name == 'speed' else '>= 0'}")
        return value
    if param.type == "name":
        if not NAME.match(text):
            raise _LineError(col, f"{param.name}: {param.describe()} (letters, digits, _)")
        return text
    if param.type == "choice":
        if text not in param.choices:
            raise _LineError(col, f"{param.name}: {param.describe()}")
        return text
    if text not in ("on", "off"):
        raise _LineError(col, f"{param.name}: on or off")
    return text == "on"


def _did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, options, n=1)
    return f" (did you mean {close[0]}?)" if close else ""


def _parse_directive(tokens: list[tuple[str, int]], end: int) -> tuple[str, str]:
    """``@part <name>`` / ``@skill <name>`` -> (directive, value); ``-`` gives ""."""
    (word, col), rest = tokens[0], tokens[1:]
    key = word[1:]
    if key not in DIRECTIVES:
        names = [f"@{d}" for d in DIRECTIVES]
        raise _LineError(col, f"a directive, one of {', '.join(names)}{_did_you_mean(word, names)}")
    usage = f"@{key} <name>"
    if key == "skill":
        what = f"skill: one of {', '.join(SKILLS)}, or {CLEAR} (none)"
    else:
        what = f"part: a name (letters, digits, _), or {CLEAR} (none)"
    if not rest:
        raise _LineError(end, f"{what} ({usage})")
    (value, vcol), extra = rest[0], rest[1:]
    if extra:
        raise _LineError(extra[0][1], f"end of line ({usage})")
    if value == CLEAR:
        return key, ""
    if key == "skill" and value not in SKILLS:
        raise _LineError(vcol, what + _did_you_mean(value, SKILLS))
    if key == "part" and not NAME.match(value):
        raise _LineError(vcol, what)
    return key, value


def _parse_point(tokens: list[tuple[str, int]], end: int) -> tuple[str, Point]:
    """``@point <name> <x> <y> <z> [<yaw>] [world|vision]`` (mm, deg)."""
    usage = "@point <name> <x> <y> <z> [<yaw>] [world|vision]"
    rest = tokens[1:]
    if not rest or not NAME.match(rest[0][0]):
        raise _LineError(rest[0][1] if rest else end, f"point name: a name (letters, digits, _) ({usage})")
    name, values, frame = rest[0][0], [], "world"
    for token, col in rest[1:]:
        if token in FRAMES and len(values) >= 3:
            frame = token
            if (token, col) != rest[-1]:
                raise _LineError(rest[rest.index((token, col)) + 1][1], f"end of line ({usage})")
            break
        if len(values) == 4:
            raise _LineError(col, f"world, vision or end of line ({usage})")
        if not FLOAT.match(token) or not math.isfinite(float(token)):
            raise _LineError(col, f"{'xyz'[len(values)] if len(values) < 3 else 'yaw'}: a number ({usage})")
        values.append(float(token))
    if len(values) < 3:
        raise _LineError(end, f"{'xyz'[len(values)]}: a number ({usage})")
    return name, Point(tuple(values[:3]), values[3] if len(values) > 3 else 0.0, frame)


def _parse_line(text: str, number: int) -> Instruction | tuple[str, str] | Point | None:
    """An instruction, a directive's (key, value), or None for a blank or comment line."""
    code = text.split("#", 1)[0]
    tokens = [(m.group(), m.start() + 1) for m in TOKEN.finditer(code)]
    if not tokens:
        return None
    if tokens[0][0] == "@point":
        return _parse_point(tokens, len(code.rstrip()) + 2)
    if tokens[0][0].startswith("@"):
        return _parse_directive(tokens, len(code.rstrip()) + 2)
    (name, col), rest = tokens[0], tokens[1:]
    spec = SPECS.get(name)
    if spec is None:
        raise _LineError(col, f"an instruction, one of {', '.join(SPECS)}{_did_you_mean(name, SPECS)}")
    args: dict = {}
    positional = [p for p in spec.params if p.required]
    for token, col in rest:
        if "=" in token:
            key, _, raw = token.partition("=")
            param = next((p for p in spec.params if p.name == key), None)
            if param is None:
                raise _LineError(col, f"an argument of {spec.usage()}")
            vcol = col + len(key) + 1
        else:
            if not positional:
                raise _LineError(col, f"end of line ({spec.usage()})")
            param, raw, vcol = positional.pop(0), token, col
        if param.name in args:
            raise _LineError(col, f"{param.name} given once ({spec.usage()})")
        if param in positional:
            positional.remove(param)
        args[param.name] = _value(param, raw, vcol)
    if positional:
        missing = positional[0]
        raise _LineError(len(code.rstrip()) + 2, f"{missing.name}: {missing.describe()} ({spec.usage()})")
    if spec.name == "ForceControlAxis" and args["force_min"] > args["force_max"]:
        raise _LineError(tokens[0][1], "force_min <= force_max")
    for p in spec.params:
        args.setdefault(p.name, p.default)
    return Instruction(spec.name, args, number)


def parse(text: str, source: str = "<string>", taught=()) -> Script:
    """A script from its text; raises ScriptError naming every malformed line, and every RobotMove
    to a point neither an ``@point`` line of the script nor ``taught`` (names taught before it, as a
    pendant's) defines."""
    instructions, errors = [], []
    labels = {d: "" for d in DIRECTIVES}  # the current @part / @skill
    points: dict[str, tuple[Point, int]] = {}  # name -> (point, line)
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            parsed = _parse_line(line, number)
        except _LineError as err:
            errors.append(Problem(source, number, err.col, err.expected))
            continue
        if isinstance(parsed, tuple) and isinstance(parsed[1], Point):
            if parsed[0] in points:
                errors.append(Problem(source, number, line.index(parsed[0]) + 1, f"a new point name ({parsed[0]!r} "
                                      f"is defined on line {points[parsed[0]][1]})"))
            points[parsed[0]] = (parsed[1], number)
        elif isinstance(parsed, tuple):
            labels[parsed[0]] = parsed[1]
        elif parsed is not None:
            instructions.append(replace(parsed, **labels))
    errors += _undefined_points(instructions, {**dict.fromkeys(taught), **points}, text.splitlines(), source)
    if errors:
        raise ScriptError(sorted(errors, key=lambda e: (e.line, e.col)))
    return Script(tuple(instructions), source, {n: p for n, (p, _) in points.items()})


def _undefined_points(instructions, points: dict, lines: list[str], source: str) -> list[Problem]:
    """A Problem for each RobotMove to a point no ``@point`` line defines (anywhere in the script)."""
    out = []
    for ins in instructions:
        name = ins.args.get("point") if ins.name == "RobotMove" else None
        if name is not None and name not in points:
            text = lines[ins.line - 1].split("#", 1)[0]
            col = text.index(name, text.index("RobotMove") + len("RobotMove")) + 1
            defined = f"one of {', '.join(points)}" if points else "none is defined"
            out.append(Problem(source, ins.line, col, f"point: a point an @point line defines ({defined})"
                               + _did_you_mean(name, points)))
    return out


def parse_file(path) -> Script:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScriptError([Problem(str(path), 1, 1, f"UTF-8 text ({exc.reason} at byte {exc.start})")]) from None
    return parse(text, source=str(path))
