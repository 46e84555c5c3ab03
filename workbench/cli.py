"""`workbench VERB [ARGS]`: dispatch a verb to its Hydra app.

A first argument without ``=`` (a file or run directory) becomes ``file=...`` / ``run=...``, so
``workbench view demo_000.rrd`` and ``workbench recover demo_000.mcap`` read naturally; for
learn / evaluate / report, ``experiment=X`` means the newest run of experiment X (``name=X``).
"""

from __future__ import annotations

import importlib
import os
import sys

# the learners' matrices are small: OpenBLAS's threads only wait on each other (seed 000's skills fit in
# 1.2 s with one thread, 32 s with the default two on a busy 2-core machine); set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from workbench.experiment import Verb, experiments  # noqa: E402 (after the thread setting)
from workbench.record.topics import markdown_table  # noqa: E402

VERBS = {
    "record": ("workbench.apps.record", None, "record scripted demonstrations (Hydra overrides)"),
    "report": ("workbench.apps.report", "run", "write reports/<experiment>/index.{md,html}"),
    "learn": ("workbench.apps.learn", "run", "fit the models of a run as its experiment defines them: <run>/models/"),
    "evaluate": ("workbench.apps.evaluate", "run", "evaluate a run as its experiment defines it (BLEU, Table I, ...): <run>/evaluation.json"),
    "view": ("workbench.apps.view", "file", "open a .rrd (or .mcap) in the Rerun viewer"),
    "recover": ("workbench.apps.recover", "file", "rebuild a valid .mcap/.rrd from a killed recording"),
    "teleop": ("workbench.apps.teleop", "teleop.replay",
               "demonstrate at the keyboard console (cell=precision|modular), live in Rerun; or replay keys"),
    "reproduce": ("workbench.apps.reproduce", None,
                  "every experiment end to end: size=quick (make demo) | full (make reproduce, the papers' protocols)"),
    "topics": (None, None, "print the topic table"),
    "experiments": (None, None, "list the installed experiments, their presets and verbs"),
}


NAMED_BY_EXPERIMENT = ("learn", "evaluate", "report")


def experiment_verbs() -> dict[str, Verb]:
    """Verbs the experiments add (e.g. amp_hmm's run-script)."""
    return {name: verb for exp in experiments().values() for name, verb in exp.verbs().items()}


def usage() -> str:
    lines = ["usage: workbench VERB [ARGS...]", "", "verbs:"]
    lines += [f"  {v:12s} {h}" for v, (_, _, h) in VERBS.items()]
    lines += [f"  {v:12s} {verb.help}" for v, verb in experiment_verbs().items()]
    lines += ["", "ARGS are Hydra overrides (key=value, --multirun, --help, --cfg job)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    verb, args = argv[0], argv[1:]
    extra = experiment_verbs()
    if verb not in VERBS and verb not in extra:
        print(f"workbench: unknown verb {verb!r}\n\n{usage()}", file=sys.stderr)
        return 2
    if verb == "topics":
        print(markdown_table())
        return 0
    if verb == "experiments":
        print(experiments_table())
        return 0
    if verb in extra:  # an experiment's verb: an app with its own leading overrides
        module, positional, prefix = extra[verb].app, extra[verb].positional, list(extra[verb].overrides)
    else:
        (module, positional, _), prefix = VERBS[verb], []
    if positional and args and "=" not in args[0] and not args[0].startswith("-"):
        args = [f"{positional}='{args[0]}'", *args[1:]]  # quoted: paths may hold Hydra syntax
    args = prefix + args
    if verb == "teleop":  # `replay=FILE` is short for teleop.replay (quoted: paths may hold Hydra syntax)
        args = [f"teleop.replay='{a.split('=', 1)[1]}'" if a.startswith("replay=") else a for a in args]
    if verb in NAMED_BY_EXPERIMENT:  # `experiment=X` finds the runs of experiment X, as `record` made them
        args = [f"name={a.split('=', 1)[1]}" if a.startswith("experiment=") else a for a in args]
    sys.argv = [f"workbench {verb}", *args]
    importlib.import_module(module).main()
    return 0


def experiments_table() -> str:
    lines = ["| experiment | demo.name | presets (experiment=...) | verbs | what |", "|---|---|---|---|---|"]
    for exp in experiments().values():
        presets = ", ".join(exp.preset_names()) or "-"
        lines.append(f"| `{exp.name}` | `{exp.demo}` | {presets} | {', '.join(exp.verbs()) or '-'} | {exp.summary} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
