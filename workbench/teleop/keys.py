"""The console's keys, declared once: the console binds them, its help screen and README list them,
and a replay feeds them back.

Keys are Textual's key names (``right``, ``shift+tab``, ``left_square_bracket``). A *key script*
is a text file of such names, one per line, optionally followed by a repeat count (``right 5``);
``#`` starts a comment, and ``[``, ``]``, ``?`` may stand for their names.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..learn.actions import VARIABLES

PRECISION, MODULAR = "precision", "modular"
BOTH = (PRECISION, MODULAR)


@dataclass(frozen=True)
class Key:
    key: str  # Textual key name
    command: str
    help: str
    cells: tuple[str, ...] = BOTH  # the operator kinds it works on
    label: str = ""  # how the console shows the key (default: the key name)

    @property
    def shown(self) -> str:
        return self.label or self.key


ATTENTION = tuple(VARIABLES)  # keys 1-8 toggle Ip1, Id1, Ip2, Id2, m, f, grip, glue

KEYS: tuple[Key, ...] = (
    Key("n", "start", "start a demonstration: a fresh cell, recorded from here"),
    Key("enter", "finish", "finish the demonstration (outcome success); the files are complete"),
    Key("delete", "discard", "discard the demonstration: its files move to discarded/"),
    Key("tab", "next_manipulator", "select the next manipulator (module)"),
    Key("shift+tab", "previous_manipulator", "select the previous manipulator"),
    Key("down", "next_axis", "select the next axis", label="↓"),
    Key("up", "previous_axis", "select the previous axis", label="↑"),
    Key("right", "jog_plus", "jog the axis one step in +", label="→"),
    Key("left", "jog_minus", "jog the axis one step in -", label="←"),
    Key("right_square_bracket", "larger_step", "larger jog step", label="]"),
    Key("left_square_bracket", "smaller_step", "smaller jog step", label="["),
    Key("g", "gripper", "open / close the gripper of the manipulator"),
    Key("i", "next_io", "select the next IO (fixture, glue, screwdriver, light)"),
    Key("o", "toggle_io", "switch the selected IO on / off"),
    Key("w", "wait", "let the cell run for teleop.wait s (glue flows)"),
    *(Key(str(i + 1), f"attend_{v}", f"selective attention on {v}: {VARIABLES[v]}", (PRECISION,))
      for i, v in enumerate(ATTENTION)),
    Key("0", "attend_none", "clear the selective attention", (PRECISION,)),
    Key("k", "next_skill", "label what follows with the next skill (@skill)", (MODULAR,)),
    Key("j", "previous_skill", "label what follows with the previous skill", (MODULAR,)),
    Key("shift+right", "force_plus", "force-guarded jog in + (ForceControlAxis within teleop.force_band)",
        (MODULAR,), label="shift+→"),
    Key("shift+left", "force_minus", "force-guarded jog in -", (MODULAR,), label="shift+←"),
    Key("p", "tray_pose", "ImageProcessing tray_pose: find the target part in the tray", (MODULAR,)),
    Key("e", "pose_error", "ImageProcessing pose_error: the target part against the basal part", (MODULAR,)),
    Key("a", "adjust", "AdjustWithResult: the MAM corrects by the last pose error", (MODULAR,)),
    Key("r", "robot_adjust", "RobotAdjusting: the robot goes above the part tray_pose found", (MODULAR,)),
    Key("question_mark", "help", "show / hide this help", label="?"),
    Key("q", "quit", "quit; a demonstration in progress is kept, outcome interrupted"),
)
ALIASES = {"[": "left_square_bracket", "]": "right_square_bracket", "?": "question_mark", "return": "enter"}


class KeyScriptError(ValueError):
    """A key script names an unknown key or a bad count; the message gives file and line."""


def keymap(cell: str) -> dict[str, Key]:
    """Key name -> Key, for the keys that work on ``cell`` (precision | modular)."""
    return {k.key: k for k in KEYS if cell in k.cells}


def parse_keys(text: str, cell: str, source: str = "<string>") -> list[str]:
    """The key names of a key script, repeats expanded."""
    known, out = keymap(cell), []
    for number, line in enumerate(text.splitlines(), 1):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        name = ALIASES.get(words[0], words[0])
        if name not in known:
            raise KeyScriptError(f"{source}:{number}: unknown key {words[0]!r} for the {cell} cell; expected one "
                                 f"of: {', '.join(known)}")
        count = words[1] if len(words) > 1 else "1"
        if len(words) > 2 or not count.isdigit() or int(count) < 1:
            raise KeyScriptError(f"{source}:{number}: expected `KEY [COUNT]` with COUNT a positive integer, "
                                 f"got {line.strip()!r}")
        out += [name] * int(count)
    return out


def read_key_script(path, cell: str) -> list[str]:
    path = Path(path)
    return parse_keys(path.read_text(), cell, str(path))


def help_rows(cell: str) -> list[tuple[str, str]]:
    return [(k.shown, k.help) for k in KEYS if cell in k.cells]


def markdown_table() -> str:
    lines = ["| key | command | cells | what it does |", "|---|---|---|---|"]
    lines += [f"| `{k.shown}` | {k.command} | {', '.join(k.cells)} | {k.help} |" for k in KEYS]
    return "\n".join(lines)
