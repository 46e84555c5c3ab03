"""The console's keys, declared once: the console binds them, its help screen and README list them,
and a replay feeds them back.

``KEYS`` are the generic keys, the same on every cell; an experiment adds its own (its
``TeleopKit.keys``: seed 001's attention, seed 000's pendant), which come before the help and quit
keys (``key_table``). ``markdown_table(kits)`` prints the full table, README's.

Keys are Textual's key names (``right``, ``shift+tab``, ``left_square_bracket``). A *key script*
is a text file of such names, one per line, optionally followed by a repeat count (``right 5``);
``#`` starts a comment, and ``[``, ``]``, ``?`` may stand for their names.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence


@dataclass(frozen=True)
class Key:
    key: str  # Textual key name
    command: str
    help: str
    label: str = ""  # how the console shows the key (default: the key name)
    strip: bool = True  # on the console's key strip (a kit sums up the ones that are not: `TeleopKit.strip`)

    @property
    def shown(self) -> str:
        return self.label or self.key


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
    Key("question_mark", "help", "show / hide this help", label="?"),
    Key("q", "quit", "quit; a demonstration in progress is kept, outcome interrupted"),
)
CLOSING = ("help", "quit")  # the generic keys listed after an experiment's
ALIASES = {"[": "left_square_bracket", "]": "right_square_bracket", "?": "question_mark", "return": "enter"}


class KeyScriptError(ValueError):
    """A key script names an unknown key or a bad count; the message gives file and line."""


def _split(extra: Sequence[Key] = ()) -> tuple[list[Key], list[Key], list[Key]]:
    opening = [k for k in KEYS if k.command not in CLOSING]
    return opening, list(extra), [k for k in KEYS if k.command in CLOSING]


def key_table(extra: Sequence[Key] = ()) -> tuple[Key, ...]:
    """The generic keys with an experiment's ``extra`` ones, in the order the help lists them."""
    opening, extra, closing = _split(extra)
    keys = (*opening, *extra, *closing)
    taken: dict[str, str] = {}
    for k in keys:
        if k.key in taken:
            raise ValueError(f"key {k.key!r} is both {taken[k.key]} and {k.command}")
        taken[k.key] = k.command
    return keys


def keymap(kit) -> dict[str, Key]:
    """Key name -> Key, for the keys that work with ``kit`` (a TeleopKit: the generic ones and its own)."""
    return {k.key: k for k in key_table(kit.keys)}


def parse_keys(text: str, kit, source: str = "<string>") -> list[str]:
    """The key names of a key script for ``kit``'s cell, repeats expanded."""
    known, out = keymap(kit), []
    for number, line in enumerate(text.splitlines(), 1):
        words = line.split("#", 1)[0].split()
        if not words:
            continue
        name = ALIASES.get(words[0], words[0])
        if name not in known:
            raise KeyScriptError(f"{source}:{number}: unknown key {words[0]!r} for the {kit.kind} cell; expected "
                                 f"one of: {', '.join(known)}")
        count = words[1] if len(words) > 1 else "1"
        if len(words) > 2 or not count.isdigit() or int(count) < 1:
            raise KeyScriptError(f"{source}:{number}: expected `KEY [COUNT]` with COUNT a positive integer, "
                                 f"got {line.strip()!r}")
        out += [name] * int(count)
    return out


def read_key_script(path, kit) -> list[str]:
    path = Path(path)
    return parse_keys(path.read_text(), kit, str(path))


def help_rows(kit) -> list[tuple[str, str]]:
    return [(k.shown, k.help) for k in key_table(kit.keys)]


def markdown_table(kits: Iterable) -> str:
    """The key table of every kit (README's): the generic keys work on all their cells, an
    experiment's keys on its own."""
    kits = list(kits)
    everywhere = ", ".join(kit.kind for kit in kits)
    opening, _, closing = _split()
    rows = [(k, everywhere) for k in opening] + [(k, kit.kind) for kit in kits for k in kit.keys] + \
        [(k, everywhere) for k in closing]
    lines = ["| key | command | cells | what it does |", "|---|---|---|---|"]
    lines += [f"| `{k.shown}` | {k.command} | {cells} | {k.help} |" for k, cells in rows]
    return "\n".join(lines)
