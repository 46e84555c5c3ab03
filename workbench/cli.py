"""`workbench VERB [ARGS]`: dispatch a verb to its Hydra app.

A first argument without ``=`` (a file or run directory) becomes ``file=...`` / ``run=...``, so
``workbench view demo_000.rrd`` and ``workbench recover demo_000.mcap`` read naturally; for
learn / evaluate / report, ``experiment=X`` means the newest run of experiment X (``name=X``).
"""

from __future__ import annotations

import importlib
import sys

VERBS = {
    "record": ("workbench.apps.record", None, "record scripted demonstrations (Hydra overrides)"),
    "report": ("workbench.apps.report", "run", "write reports/<experiment>/index.{md,html}"),
    "learn": ("workbench.apps.learn", "run", "fit the skill models of a run: <run>/models/"),
    "evaluate": ("workbench.apps.evaluate", "run", "BLEU, leave-one-part-out, closed loop: <run>/evaluation.json"),
    "run-script": ("workbench.apps.record", "demo.script",
                   "execute an AMP script file on a cell and record it (e.g. cell=modular)"),
    "view": ("workbench.apps.view", "file", "open a .rrd (or .mcap) in the Rerun viewer"),
    "recover": ("workbench.apps.recover", "file", "rebuild a valid .mcap/.rrd from a killed recording"),
    "teleop": ("workbench.apps.teleop", "teleop.replay",
               "demonstrate at the keyboard console (cell=precision|modular), live in Rerun; or replay keys"),
    "topics": (None, None, "print the topic table"),
}


NAMED_BY_EXPERIMENT = ("learn", "evaluate", "report")


def usage() -> str:
    lines = ["usage: workbench VERB [ARGS...]", "", "verbs:"]
    lines += [f"  {v:10s} {h}" for v, (_, _, h) in VERBS.items()]
    lines += ["", "ARGS are Hydra overrides (key=value, --multirun, --help, --cfg job)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    verb, args = argv[0], argv[1:]
    if verb not in VERBS:
        print(f"workbench: unknown verb {verb!r}\n\n{usage()}", file=sys.stderr)
        return 2
    module, positional, _ = VERBS[verb]
    if verb == "topics":
        from .record.topics import markdown_table

        print(markdown_table())
        return 0
    if positional and args and "=" not in args[0] and not args[0].startswith("-"):
        args = [f"{positional}='{args[0]}'", *args[1:]]  # quoted: paths may hold Hydra syntax
    if verb == "run-script":  # a recording of one demo whose teacher is the script
        args = ["demo=amp", "demos=1", "name=run_script", *args]
    if verb == "teleop":  # `replay=FILE` is short for teleop.replay (quoted: paths may hold Hydra syntax)
        args = [f"teleop.replay='{a.split('=', 1)[1]}'" if a.startswith("replay=") else a for a in args]
    if verb in NAMED_BY_EXPERIMENT:  # `experiment=X` finds the runs of experiment X, as `record` made them
        args = [f"name={a.split('=', 1)[1]}" if a.startswith("experiment=") else a for a in args]
    sys.argv = [f"workbench {verb}", *args]
    importlib.import_module(module).main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
