"""Shell completion of `workbench`: verbs, then a verb's config groups (``cell=`` -> its options),
keys (``demo`` -> ``demo=``, ``demo.``, ``demos=``; ``physics.`` -> ``physics.dt=``, ...; a dict's
entries from the config the line composes: ``cell.cameras.`` -> ``cell.cameras.top.``) and files
for its positional argument.

`workbench completion bash` prints the bash script (``source <(workbench completion bash)``), which
asks ``workbench __complete`` with the line in ``COMP_LINE``. Hydra's protocol is answered too:
``workbench -sc install=bash`` prints the same script, and ``workbench -sc query=bash`` (the query of
Hydra's own script, whose words keep their ``=``) prints the candidates separated by spaces.
"""

from __future__ import annotations

import glob
import os
import re

from workbench.cli.keys import NAME, nodes

OPTIONS = ("--help", "--hydra-help", "--cfg", "--multirun", "--info")
SHELLS = ("bash",)

BASH = r"""# bash completion of `workbench` (source <(workbench completion bash), or save it as
# ~/.local/share/bash-completion/completions/workbench)
_workbench() {
    local IFS=$'\n'
    COMPREPLY=($(COMP_LINE="${COMP_LINE:0:COMP_POINT}" COMP_WORDBREAKS="$COMP_WORDBREAKS" \
        "${COMP_WORDS[0]}" __complete 2>/dev/null))
    if [[ ${#COMPREPLY[@]} -eq 1 && ${COMPREPLY[0]} == *[=./] ]]; then
        compopt -o nospace 2>/dev/null  # a key, a node or a folder: the word goes on
    fi
}
complete -o default -F _workbench workbench
"""


def script(shell: str) -> str:
    if shell not in SHELLS:
        from workbench.errors import ConfigError

        raise ConfigError("shell", f"no completion for {shell!r}; expected one of: {', '.join(SHELLS)}")
    return BASH


def split_line(line: str) -> tuple[list[str], str]:
    """(the words before the one being completed, that word) of a command line (``workbench`` first)."""
    words = line.split()
    if not line or line[-1].isspace():
        return words[1:], ""
    return words[1:-1], words[-1]


def verbs() -> list[str]:
    from workbench.cli import VERBS, experiment_verbs

    return [*VERBS, *experiment_verbs(), "completion", "help"]


def candidates(words: list[str], current: str) -> list[str]:
    """Every word that can replace ``current`` after ``workbench WORDS...``."""
    if not words:
        return sorted(v for v in verbs() if v.startswith(current))
    verb, args = words[0], words[1:]
    if verb == "completion":
        return [s for s in SHELLS if s.startswith(current)] if not args else []
    if verb == "help":
        return sorted(v for v in verbs() if v.startswith(current)) if not args else []
    from workbench.cli import VERBS, experiment_verbs
    from workbench.cli.help import Group, experiment_names, groups, named_by_experiment, schema_type, spec

    if verb not in VERBS and verb not in experiment_verbs():
        return []
    if current.startswith("-"):
        return [o for o in OPTIONS if o.startswith(current)]
    s = spec(verb)
    if s.config is None:
        return []
    found = {g.name: g for g in groups(s.config)}
    if named_by_experiment(verb):  # experiment=X: the newest run of X
        found["experiment"] = Group("experiment", "", experiment_names())
    key, eq, value = current.partition("=")
    name = key.lstrip("+~")
    if eq:
        if name in found:
            return [f"{key}={o}" for o in found[name].options if o.startswith(value)]
        leaf = next((k for n in nodes(schema_type(s.config), hide=s.unused) for k in n.keys if k.path == name), None)
        if leaf is not None and leaf.type == "bool":
            return [f"{key}={v}" for v in ("true", "false") if v.startswith(value)]
        return []  # a value: the shell completes file names
    out = _keys(s, found, name, [*s.leading, *args])
    out = [key[: len(key) - len(name)] + c for c in out]  # keep a leading + or ~
    if s.positional and not any("=" not in a and not a.startswith("-") for a in args):
        out += _files(current)
    return sorted(set(out))


def _keys(s, found: dict, prefix: str, args: list[str]) -> list[str]:
    """The next path segment of every key and node below ``prefix``'s parent that starts with it:
    ``key=``, ``node.``; a group at the top level as ``group=``."""
    from workbench.cli.help import schema_type

    parent, _, partial = prefix.rpartition(".")
    here = parent.split(".") if parent else []
    tree = nodes(schema_type(s.config), hide=s.unused)
    leaves = {k.path for n in tree for k in n.keys}
    out = {f"{g}=" for g in found if not parent and g.startswith(partial) and "${" not in found[g].default}
    entries: list[str] | None = None  # of the dict at `parent`, composed once
    for path in [*leaves, *(n.path for n in tree if n.path)]:
        segments = path.split(".")
        if len(segments) <= len(here) or not _matches(segments[: len(here)], here):
            continue
        nxt, last, is_leaf = segments[len(here)], len(segments) == len(here) + 1, path in leaves
        if nxt == NAME and entries is None:
            entries = _entries(s, args, here)
        names = entries if nxt == NAME else [nxt]
        for n in names:
            if n.startswith(partial):
                out.add(".".join([*here, n]) + ("=" if last and is_leaf else "."))
    return sorted(out)


def _matches(pattern: list[str], words: list[str]) -> bool:
    return all(p == w or p == NAME for p, w in zip(pattern, words))


def _entries(s, args: list[str], here: list[str]) -> list[str]:
    """The entries of the dict at ``here`` in the config the command line composes (the cell's cameras)."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from workbench.apps import CONF_DIR
    from workbench.experiment import register_configs

    register_configs()
    chosen = [a for a in args if re.match(r"^[\w/]+=[\w.-]+$", a) and "." not in a.split("=", 1)[0]]
    try:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(s.config, overrides=chosen)
        node = OmegaConf.select(cfg, ".".join(here))
    except Exception:  # noqa: BLE001 - a line that does not compose yet: no entries to offer
        return []
    return [str(k) for k in node.keys()] if OmegaConf.is_dict(node) else []


def _files(current: str) -> list[str]:
    return [p + ("/" if os.path.isdir(p) else "") for p in glob.glob(glob.escape(current) + "*")]


def bash_words(found: list[str], current: str, wordbreaks: str) -> list[str]:
    """The candidates as bash replaces its current word: the part after ``current``'s last word break
    (bash splits ``experiment=am`` at ``=``, so it completes ``am``)."""
    cut = max((current.rfind(c) for c in wordbreaks if c not in " \t\n"), default=-1)
    return [c[cut + 1:] for c in found]


def complete_bash(line: str, wordbreaks: str | None = None) -> list[str]:
    """`workbench __complete`: the candidates for ``line`` (COMP_LINE up to the cursor), as bash wants them."""
    words, current = split_line(line)
    breaks = os.environ.get("COMP_WORDBREAKS", "\"'><=;|&(:") if wordbreaks is None else wordbreaks
    return bash_words(candidates(words, current), current, breaks)


def hydra_query(line: str) -> str:
    """`workbench -sc query=bash`: Hydra's script removed ``=`` from the word breaks and filters the
    words itself (``compgen -W``), so whole words, separated by spaces."""
    words, current = split_line(line)
    return " ".join(candidates(words, current))
