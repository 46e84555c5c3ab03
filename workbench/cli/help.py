"""`workbench VERB --help`: the verb's purpose, its positional argument, the config groups its
primary config composes (with their options) and its documented keys (type, default, unit and
comment, from the structured configs: `workbench.cli.keys`). Hydra's own help stays reachable:
`--cfg job` prints the composed config, `--hydra-help` Hydra's options."""

from __future__ import annotations

import ast
import functools
import importlib.util
import shutil
import textwrap
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import yaml

from workbench.cli.keys import Node, nodes

wrap = functools.partial(textwrap.wrap, break_on_hyphens=False, break_long_words=False)  # paths stay whole
INTERNAL_OPTIONS = ("schema",)  # the structured node a group's YAML files merge onto (`defaults: [schema]`)
SWEEP_GROUPS = ("hydra/launcher",)  # offered where the primary config sweeps (`hydra.sweep`)
# keys of a verb's schema that the verb does not use (the schema is shared with other verbs)
UNUSED = {"record": ("teleop",), "recover": ("web",), "teleop": ("demos", "jobs"), "learn": ("evaluate", "jobs")}


@dataclass(frozen=True)
class VerbSpec:
    """What the help of one verb is made of."""

    verb: str
    purpose: str
    app: str | None  # the Hydra app's module
    config: str | None  # its primary config (conf/<config>.yaml)
    positional: str | None  # the key a first argument without `=` sets
    leading: tuple[str, ...] = ()  # overrides put before the user's (an experiment's verb)
    unused: tuple[str, ...] = ()


def spec(verb: str) -> VerbSpec:
    """The help parts of a built-in verb or an experiment's verb."""
    from workbench.cli import VERBS, experiment_verbs, primary_config

    if verb in VERBS:
        app, positional, purpose = VERBS[verb]
        return VerbSpec(verb, purpose, app, primary_config(verb), positional, (), UNUSED.get(verb, ()))
    extra = experiment_verbs()[verb]
    like = next(v for v, (app, _, _) in VERBS.items() if app == extra.app)  # the built-in verb of its app
    return VerbSpec(verb, extra.help, extra.app, primary_config(verb), extra.positional, extra.overrides,
                    UNUSED.get(like, ()))


def app_doc(module: str) -> str:
    """The docstring of an app's module, read from its source (the app is not imported)."""
    found = importlib.util.find_spec(module)
    if found is None or not found.origin:
        return ""
    return ast.get_docstring(ast.parse(Path(found.origin).read_text())) or ""


def primary_defaults(config: str) -> list:
    from workbench.apps import CONF_DIR

    return (yaml.safe_load((Path(CONF_DIR) / f"{config}.yaml").read_text()) or {}).get("defaults", [])


@cache
def schema_type(config: str) -> type:
    """The dataclass of a primary config: its ``*_schema`` default."""
    from workbench.experiment import schemas

    return schemas()[next(d for d in primary_defaults(config) if isinstance(d, str) and d.endswith("_schema"))]


@dataclass(frozen=True)
class Group:
    name: str
    default: str  # the primary config's choice ("teleop_${cell}": follows another group)
    options: tuple[str, ...]


@cache
def group_options(names: tuple[str, ...]) -> dict[str, tuple[str, ...]]:
    """Config groups' options as Hydra finds them (conf/, the ConfigStore, Hydra's plugins), without
    the internal ``schema``."""
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from workbench.apps import CONF_DIR
    from workbench.experiment import register_presets

    register_presets()  # the schemas are left out: storing them costs ~0.5 s, and `schema` is not offered
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        loader = GlobalHydra.instance().config_loader()
        return {g: tuple(o for o in loader.get_group_options(g) if o not in INTERNAL_OPTIONS) for g in names}


@cache
def groups(config: str) -> tuple[Group, ...]:
    """The groups ``conf/<config>.yaml`` composes (its defaults list), then the launcher where it sweeps."""
    from workbench.apps import CONF_DIR

    chosen = []
    for entry in primary_defaults(config):
        if isinstance(entry, dict):
            ((key, choice),) = entry.items()
            if not key.startswith("override "):
                chosen.append((key, str(choice)))
    primary = yaml.safe_load((Path(CONF_DIR) / f"{config}.yaml").read_text()) or {}
    if "sweep" in (primary.get("hydra") or {}):
        chosen += [(g, "basic") for g in SWEEP_GROUPS]
    options = group_options(tuple(g for g, _ in chosen))
    return tuple(Group(g, choice, options[g]) for g, choice in chosen)


def named_by_experiment(verb: str) -> bool:
    """A verb where ``experiment=X`` means the newest run of experiment X (``name=X``)."""
    from workbench.cli import NAMED_BY_EXPERIMENT

    return verb in NAMED_BY_EXPERIMENT


def experiment_names() -> tuple[str, ...]:
    """The experiment presets (`workbench record experiment=...`), the names their runs go under."""
    return group_options(("experiment",))["experiment"]


def positional_name(key: str) -> str:
    return key.rsplit(".", 1)[-1].upper()


def usage_line(s: VerbSpec) -> str:
    pos = f" [{positional_name(s.positional)}]" if s.positional else ""
    if s.config is None:
        return f"usage: workbench {s.verb}"
    sweep = " [--multirun]" if any(g.name in SWEEP_GROUPS for g in groups(s.config)) else ""
    return f"usage: workbench {s.verb}{pos} [KEY=VALUE ...]{sweep} [--cfg job] [--hydra-help]"


def _wrap(text: str, width: int, indent: str) -> list[str]:
    return wrap(text, width=width, initial_indent=indent, subsequent_indent=indent) or [indent.rstrip()]


def key_lines(node: Node, width: int) -> list[str]:
    """A node's heading and one line per key: ``name: type = default unit``, then its comment."""
    lines = []
    if node.path:
        head = f"{node.path}:  ({node.type})" + (f" {node.doc}" if node.doc else "")
        lines += ["", *wrap(head, width=width, subsequent_indent="    ")]
    prefix = f"{node.path}." if node.path else ""
    lefts = [f"  {k.path[len(prefix):]}: {k.type} = {k.default}" + (f" {k.unit}" if k.unit else "") for k in node.keys]
    col = min(max((len(x) for x in lefts), default=0) + 2, 46)
    for left, key in zip(lefts, node.keys):
        if not key.doc:
            lines.append(left)
        elif len(left) + 2 <= col:
            wrapped = wrap(key.doc, width=max(width - col, 30))
            lines.append(left.ljust(col) + wrapped[0])
            lines += [" " * col + w for w in wrapped[1:]]
        else:
            lines.append(left)
            lines += _wrap(key.doc, width, " " * min(col, 8))
    return lines


def verb_help(verb: str, only: tuple[str, ...] = ()) -> str:
    """The text `workbench VERB --help [NODE ...]` prints (``only``: the nodes under these paths)."""
    s = spec(verb)
    width = min(shutil.get_terminal_size((100, 24)).columns, 120)
    lines = [usage_line(s), "", s.purpose]
    doc = app_doc(s.app) if s.app and not s.leading else ""  # an experiment's verb: its own line only
    for para in [p for p in doc.split("\n\n") if p.strip()]:
        lines += ["", *wrap(" ".join(para.split()), width=width, initial_indent="  ", subsequent_indent="  ")]
    if s.leading:
        lines += ["", f"runs `{s.app}` with {' '.join(s.leading)} before your overrides"]
    if s.config is None:
        return "\n".join(lines)
    schema = schema_type(s.config)
    tree = nodes(schema, hide=s.unused)
    if s.positional:
        key = next((k for n in tree for k in n.keys if k.path == s.positional), None)
        what = f": {key.doc}" if key and key.doc else ""
        lines += ["", "positional:", f"  {positional_name(s.positional)}  sets {s.positional}{what}"]
    if named_by_experiment(verb):
        lines += wrap(f"or experiment=NAME: the newest run of experiment NAME (sets name): "
                      f"{', '.join(experiment_names())}", width=width, initial_indent="  ", subsequent_indent="    ")
    found = groups(s.config)
    if found:
        lines += ["", "config groups (GROUP=OPTION; * = the default):"]
        for g in found:
            if "${" in g.default:  # e.g. teleop's demo: teleop_${cell}
                lines.append(f"  {g.name:16s} follows the config: {g.default}")
            else:
                opts = "  ".join(f"*{o}" if o == g.default else o for o in g.options)
                lines += wrap(opts, width=width, initial_indent=f"  {g.name:16s} ",
                                       subsequent_indent=" " * 19)
    lines += ["", *wrap(f"keys (KEY=VALUE; a dict's entries are NAME), with the schema's defaults; a group "
                                 f"option sets others (`workbench {verb} ... --cfg job` prints the composed config):",
                                 width=width)]
    for node in tree:
        if not only or any(node.path == o or node.path.startswith(o + ".") for o in only):
            lines += key_lines(node, width)
    return "\n".join(lines)
