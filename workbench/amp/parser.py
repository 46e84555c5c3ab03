"""Plain-text AMP scripts: one instruction a line, `#` comments, positional or name=value arguments.

    # grasp part 3
    RobotMove tray_above speed=200
    AxisMove 5 -12.5
    IO manipulator on
    ForceControlAxis 6 -4.0 0.5 2.0

Every malformed line is reported as ``source:line:col: expected ...``; ``parse`` raises one
``ScriptError`` that carries the first error's fields and all of them in ``.errors``.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass

from .language import AXIS_MOTION, SPECS, Instruction, Param, Script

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


class ScriptError(ValueError):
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


def _parse_line(text: str, number: int) -> Instruction | None:
    code = text.split("#", 1)[0]
    tokens = [(m.group(), m.start() + 1) for m in TOKEN.finditer(code)]
    if not tokens:
        return None
    (name, col), rest = tokens[0], tokens[1:]
    spec = SPECS.get(name)
    if spec is None:
        close = difflib.get_close_matches(name, SPECS, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise _LineError(col, f"an instruction, one of {', '.join(SPECS)}{hint}")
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


def parse(text: str, source: str = "<string>") -> Script:
    """A script from its text; raises ScriptError naming every malformed line."""
    instructions, errors = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        try:
            instruction = _parse_line(line, number)
        except _LineError as err:
            errors.append(Problem(source, number, err.col, err.expected))
            continue
        if instruction is not None:
            instructions.append(instruction)
    if errors:
        raise ScriptError(errors)
    return Script(tuple(instructions), source)


def parse_file(path) -> Script:
    from pathlib import Path

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScriptError([Problem(str(path), 1, 1, f"UTF-8 text ({exc.reason} at byte {exc.start})")]) from None
    return parse(text, source=str(path))
