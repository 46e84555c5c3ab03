"""The documented keys of a structured config, for `workbench VERB --help` and shell completion.

Each key's type and default come from its dataclass field, its comment from the source of the
dataclass that declares it (``workbench/config.py``, an experiment's ``config.py``): the ``#``
lines right above the field, the comment at its end and the indented ``#`` lines that continue
that comment (``#   ...`` with two or more spaces). So the comments written beside the fields stay
the one place a key is documented. Dataclasses composed by ``workbench.config.extend`` / ``schema``
name the classes they were made of (``__parts__``), whose source holds the comments.
"""

from __future__ import annotations

import ast
import dataclasses
import inspect
import io
import re
import textwrap
import tokenize
import typing
from dataclasses import dataclass
from functools import cache

from omegaconf import MISSING

NAME = "NAME"  # the path segment of a dict's entry: cell.cameras.NAME.width


@dataclass(frozen=True)
class Key:
    path: str  # dotted, e.g. physics.dt or cell.cameras.NAME.width
    type: str
    default: str  # as written on the command line; ??? = required
    unit: str  # the comment's leading unit (mm, s, Hz, ...), or ""
    doc: str  # the comment (after the unit)


@dataclass(frozen=True)
class Node:
    path: str  # dotted; "" = the root
    type: str  # the dataclass's name
    doc: str
    keys: tuple[Key, ...]


@cache
def _source_comments(cls: type) -> tuple[dict[str, tuple[str, str]], str]:
    """(field name -> (the comment above it, its own comment), the comment on the ``class`` line) of a
    dataclass's own source. A default written over several lines has its own comment on its first
    line, or on its last when the lines between have none (they then document the default's entries)."""
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):  # no source (made at run time, or a frozen app)
        return {}, ""
    tree = ast.parse(source).body[0]
    spans = [(n.lineno, n.end_lineno, n.target.id) for n in tree.body
             if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)]
    code_rows: set[int] = set()
    notes: list[tuple[int, str]] = []
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            notes.append((tok.start[0], tok.string[1:]))
        elif tok.type not in (tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                              tokenize.ENDMARKER):
            code_rows.add(tok.start[0])
    comment = dict(notes)  # row -> text
    only = {row for row in comment if row not in code_rows}  # rows that are a comment alone
    continued: dict[str, list[int]] = {}  # field -> its `#   ...` continuation rows below it
    for _, end, name in spans:
        row = end + 1
        while row in only and comment[row].startswith("  "):
            continued.setdefault(name, []).append(row)
            row += 1
    below = {row for rows in continued.values() for row in rows}
    docs = {}
    for start, end, name in spans:
        above, row = [], start - 1
        while row in only and row not in below and row != tree.lineno:
            above.insert(0, row)
            row -= 1
        inner = [r for r in range(start + 1, end) if r in comment]  # a multi-line default's entries
        own = [r for r in (start, end) if r in comment and (r == start or not inner)]
        own = sorted(set(own)) + continued.get(name, [])
        if above or own:
            docs[name] = (" ".join(comment[r].strip() for r in above), " ".join(comment[r].strip() for r in own))
    return docs, comment.get(tree.lineno, "").strip()


def field_doc(cls: type, name: str) -> tuple[str, str]:
    """(the comment above, the comment at the end) of field ``name`` of dataclass ``cls`` (or of the
    class it was composed from); empty strings where there is none."""
    for part in vars(cls).get("__parts__", (cls,)):
        if name in {f.name for f in dataclasses.fields(part)}:
            doc = _source_comments(part)[0].get(name)
            if doc:
                return doc
    return "", ""


def class_doc(cls: type) -> str:
    """A dataclass's docstring (whitespace folded), else the comment on its ``class`` line."""
    own = cls.__doc__ or ""
    if own and not own.startswith(f"{cls.__name__}("):  # dataclasses write a signature when there is none
        return " ".join(own.split())
    for part in vars(cls).get("__parts__", (cls,)):
        line = _source_comments(part)[1]
        if line:
            return line
    return ""


UNIT_WORD = r"(?:s|ms|mm|m|µm|deg|rad|Hz|px|N|mN|kg|g|nl|bytes|%)(?:·[A-Za-z]+)?(?:/[A-Za-zµ²³]+)?[²³]?"
UNIT = re.compile(rf"^({UNIT_WORD}(?: / {UNIT_WORD}| or {UNIT_WORD})?)(?:[,;:] +| +(?=[a-z(])|$)")
NUMBER = re.compile(r"^\[?-?[0-9.e+\-, ]*\]?$")


def split_unit(own: str, default: str) -> tuple[str, str]:
    """(unit, the rest) of a numeric key's comment that starts (``"mm, joint origin"``, ``"mm above
    the table"``) or ends (``"... deg"``) with its unit; ("", own) otherwise."""
    if not NUMBER.match(default) or default in ("", "[]"):
        return "", own
    m = UNIT.match(own)
    if m:
        return m.group(1), own[m.end():]
    head, _, last = own.rpartition(" ")
    return (last, head) if head and UNIT.fullmatch(last) else ("", own)


def _join(above: str, own: str) -> str:
    """A field's comment: the lines above it (often about several fields), then its own."""
    if above and own:
        return f"{above}{'' if above[-1] in '.;:' else ';'} {own}"
    return above or own


def _dataclass_of(hint) -> type | None:
    """The dataclass a hint names (``X`` or ``Optional[X]``), or None."""
    if dataclasses.is_dataclass(hint):
        return hint
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) is typing.Union and len(args) == 1 and dataclasses.is_dataclass(args[0]):
        return args[0]
    return None


def type_name(hint) -> str:
    if isinstance(hint, type) and not typing.get_args(hint):
        return hint.__name__
    args = typing.get_args(hint)
    if typing.get_origin(hint) is typing.Union:
        named = [type_name(a) for a in args if a is not type(None)]
        return " | ".join(named) + (" | None" if type(None) in args else "")
    origin = typing.get_origin(hint)
    if origin is not None and args:
        return f"{getattr(origin, '__name__', str(origin))}[{', '.join(type_name(a) for a in args)}]"
    return str(hint).replace("typing.", "")


def value_text(value) -> str:
    """A default as it is written in an override (YAML flow style)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return "???" if value == MISSING else (value if value else '""')
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {value_text(v)}" for k, v in value.items()) + "}"
    return repr(value)


def _default(f: dataclasses.Field):
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return None if f.default is dataclasses.MISSING else f.default


def nodes(cls: type, hide: tuple[str, ...] = ()) -> list[Node]:
    """Every node of the config ``cls`` (the root first, then depth first), each with its leaf keys;
    a dict of dataclasses is one node at ``<path>.NAME``. ``hide``: top-level keys left out."""
    out: list[Node] = []

    def walk(node: type, path: str, doc: str) -> None:
        hints = typing.get_type_hints(node)
        keys, children = [], []
        for f in dataclasses.fields(node):
            if not path and f.name in hide:
                continue
            hint, (above, own) = hints[f.name], field_doc(node, f.name)
            doc_f = _join(above, own)
            child = _dataclass_of(hint)
            entry = typing.get_args(hint)[1] if typing.get_origin(hint) is dict else None
            entry_cls = _dataclass_of(entry) if entry is not None else None
            sub = f"{path}.{f.name}" if path else f.name
            if child is not None:
                optional = " (null = none)" if _default(f) is None else ""
                children.append((child, sub, (doc_f or class_doc(child)) + optional))
            elif entry_cls is not None:
                children.append((entry_cls, f"{sub}.{NAME}", doc_f or class_doc(entry_cls)))
            else:
                default = value_text(_default(f))
                if own:
                    unit, rest = split_unit(own, default)
                else:  # only a comment above: it may start with the unit
                    unit, above = split_unit(above, default)
                    rest = ""
                keys.append(Key(sub, type_name(hint), default, unit, _join(above, rest)))
        if keys or not children:
            out.append(Node(path, node.__name__, doc, tuple(keys)))
        for child, sub, child_doc in children:
            walk(child, sub, child_doc)

    walk(cls, "", class_doc(cls))
    return out


def keys(cls: type, hide: tuple[str, ...] = ()) -> list[Key]:
    return [k for n in nodes(cls, hide) for k in n.keys]
