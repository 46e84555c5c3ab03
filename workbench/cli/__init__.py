"""`workbench VERB [ARGS]`: dispatch a verb to its Hydra app.

A first argument without ``=`` (a file or run directory) becomes ``file=...`` / ``run=...``, so
``workbench view demo_000.rrd`` and ``workbench recover demo_000.mcap`` read naturally; for
learn / evaluate / report, ``experiment=X`` means the newest run of experiment X (``name=X``).

An error in what the user gave (``workbench.errors.WorkbenchError``: a config value, a file, a
script; a key the config does not have; a missing argument; an unknown verb) is printed as
``workbench VERB: error: ...`` with a "did you mean" where a close name exists, and the command
exits 2, without a traceback (``WORKBENCH_DEBUG=1`` re-raises it). Other exceptions are bugs and
keep their traceback. Before a run's folder exists, `record`'s config is composed and checked
(``workbench.record.recorder.check_run``), and a ``+key=value`` the structured config does not
define is refused like a typo.

`workbench VERB --help` (`workbench.cli.help`) explains a verb from its app and structured config;
`workbench completion bash` (`workbench.cli.completion`) completes verbs, groups and keys.
"""

from __future__ import annotations

import dataclasses
import difflib
import errno
import importlib
import os
import re
import sys

# the learners' matrices are small: OpenBLAS's threads only wait on each other (seed 000's skills fit in
# 1.2 s with one thread, 32 s with the default two on a busy 2-core machine); set before numpy loads
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from workbench.errors import ConfigError, WorkbenchError  # noqa: E402
from workbench.experiment import Verb, experiments  # noqa: E402 (after the thread setting)

VERBS = {
    "record": ("workbench.apps.record", None, "record scripted demonstrations (Hydra overrides)"),
    "report": ("workbench.apps.report", "run", "write reports/<experiment>/<run>/index.{md,html}"),
    "learn": ("workbench.apps.learn", "run", "fit the models of a run as its experiment defines them: <run>/models/"),
    "evaluate": ("workbench.apps.evaluate", "run", "evaluate a run as its experiment defines it (BLEU, Table I, ...): <run>/evaluation.json"),
    "view": ("workbench.apps.view", "file", "open a .rrd (or .mcap) in the Rerun viewer"),
    "recover": ("workbench.apps.recover", "file", "rebuild a valid .mcap/.rrd from a killed recording"),
    "export": ("workbench.apps.export", "run", "write a run's demonstrations as Parquet frames + images: <run>/export/"),
    "teleop": ("workbench.apps.teleop", "teleop.replay",
               "demonstrate at the keyboard console (cell=precision|modular), live in Rerun; or replay keys"),
    "reproduce": ("workbench.apps.reproduce", None,
                  "every experiment end to end: size=quick (make demo) | full (make reproduce, the papers' protocols)"),
    "topics": (None, None, "print the topic table"),
    "experiments": (None, None, "list the installed experiments, their presets and verbs"),
}


NAMED_BY_EXPERIMENT = ("learn", "evaluate", "report", "export")
CONFIG_NAMES = {"record": "config", "learn": "stage", "evaluate": "stage", "report": "report", "view": "file",
                "recover": "file", "reproduce": "reproduce", "teleop": "teleop", "export": "export"}  # each app's primary config
EXIT_USAGE = 2
# keys renamed (the old spelling, which users' scripts have -> the key it is now), by primary config:
# recordings go to `recordings_dir`, reports to `reports_dir`, in every verb
RENAMED = {"config": {"out_dir": "recordings_dir"}, "teleop": {"out_dir": "recordings_dir"},
           "reproduce": {"out_dir": "recordings_dir"}, "report": {"out_dir": "reports_dir"},
           "export": {"out_dir": "export_dir"}}


def experiment_verbs() -> dict[str, Verb]:
    """Verbs the experiments add (e.g. amp_hmm's run-script)."""
    return {name: verb for exp in experiments().values() for name, verb in exp.verbs().items()}


def primary_config(verb: str) -> str | None:
    """The primary config (conf/<name>.yaml) of a verb; an experiment's verb: that of its app's verb."""
    if verb in VERBS:
        return CONFIG_NAMES.get(verb)
    app = experiment_verbs()[verb].app
    return next((CONFIG_NAMES.get(v) for v, (module, _, _) in VERBS.items() if module == app), None)


def renamed_keys(verb: str, args: list[str]) -> list[str]:
    """``args`` with the old spellings of renamed keys (``RENAMED``) as the new ones, each noted once."""
    renames = RENAMED.get(primary_config(verb) or "", {})
    out = []
    for arg in args:
        sign = arg[: len(arg) - len(arg.lstrip("+~"))]
        key, eq, value = arg[len(sign):].partition("=")
        if key in renames:
            print(f"workbench {verb}: note: {key} is now {renames[key]} (the old name works, for now)", file=sys.stderr)
            arg = f"{sign}{renames[key]}{eq}{value}"
        out.append(arg)
    return out


def usage() -> str:
    lines = ["usage: workbench VERB [ARGS...]", "", "verbs:"]
    lines += [f"  {v:12s} {h}" for v, (_, _, h) in VERBS.items()]
    lines += [f"  {v:12s} {verb.help}" for v, verb in experiment_verbs().items()]
    lines += [f"  {'help':12s} help VERB: what `workbench VERB --help` prints",
              f"  {'completion':12s} completion bash: the shell completion script (source <(workbench completion bash))"]
    lines += ["", "ARGS are Hydra overrides (key=value, --multirun, --cfg job, --hydra-help);",
              "`workbench VERB --help` lists a verb's argument, config groups and keys."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print(usage())
        return 0
    verb, args = argv[0], argv[1:]
    if verb in ("completion", "__complete", "help") or "-sc" in argv or "--shell-completion" in argv:
        try:
            return shell_or_help(verb, args, argv)
        except WorkbenchError as exc:  # a shell there is no completion for
            print(f"workbench {verb}: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
    extra = experiment_verbs()
    if verb not in VERBS and verb not in extra:
        hint = did_you_mean(verb, [*VERBS, *extra])
        print(f"workbench: error: unknown verb {verb!r}{hint}\n\n{usage()}", file=sys.stderr)
        return EXIT_USAGE
    if "-h" in args or "--help" in args:  # ours; Hydra's: --hydra-help, --cfg job
        from workbench.cli.help import verb_help

        return emit(verb_help(verb, tuple(a for a in args if not a.startswith("-") and "=" not in a)))
    if verb == "topics":
        from workbench.record.topics import markdown_table  # deferred: it loads rerun (~1.5 s), which the rest need not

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
    args = prefix + renamed_keys(verb, args)
    if verb == "teleop":  # `replay=FILE` is short for teleop.replay (quoted: paths may hold Hydra syntax)
        args = [f"teleop.replay='{a.split('=', 1)[1]}'" if a.startswith("replay=") else a for a in args]
    if verb in NAMED_BY_EXPERIMENT:  # `experiment=X` finds the runs of experiment X, as `record` made them
        args = [f"name={a.split('=', 1)[1]}" if a.startswith("experiment=") else a for a in args]
    sys.argv = [f"workbench {verb}", *args]
    return run_app(verb, module, args, positional)


def shell_or_help(verb: str, args: list[str], argv: list[str]) -> int:
    """`workbench completion SHELL` (the script), `workbench __complete` (the script's query),
    Hydra's `-sc install=bash` / `-sc query=bash`, and `workbench help VERB`."""
    from workbench.cli import completion

    if verb == "help":
        if not args:
            print(usage())
            return 0
        argv = [args[0], "--help", *args[1:]]
        return main(argv)
    if verb == "__complete":
        print("\n".join(completion.complete_bash(os.environ.get("COMP_LINE", ""))))
        return 0
    if verb == "completion":
        print(completion.script(args[0] if args else "bash"), end="")
        return 0
    flag = "-sc" if "-sc" in argv else "--shell-completion"
    request = argv[argv.index(flag) + 1] if argv.index(flag) + 1 < len(argv) else ""
    action, _, shell = request.partition("=")
    if action == "query":
        print(completion.hydra_query(os.environ.get("COMP_LINE", "")))
    elif action == "install":
        print(completion.script(shell or "bash"), end="")
    elif action == "uninstall":
        print("complete -r workbench")
    else:
        print(f"workbench: error: {flag} {request!r}: expected install=bash, uninstall=bash or query=bash",
              file=sys.stderr)
        return EXIT_USAGE
    return 0


def emit(text: str) -> int:
    """Print ``text``; a reader that stops early (`workbench record --help | head`) is no error."""
    try:
        print(text, flush=True)
    except BrokenPipeError:  # as Python's docs advise: no second error when the interpreter flushes stdout
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


def did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1)
    return f" (did you mean {close[0]}?)" if close else ""


def run_app(verb: str, module: str, args: list[str], positional: str | None = None) -> int:
    """Run a verb's Hydra app; an error in what the user gave is one message and exit 2."""
    debug = os.environ.get("WORKBENCH_DEBUG") == "1" or os.environ.get("HYDRA_FULL_ERROR") == "1"
    os.environ["HYDRA_FULL_ERROR"] = "1"  # Hydra re-raises the app's errors, so they are reported here
    try:
        if verb in CONFIG_NAMES:
            precheck(verb, args)
        importlib.import_module(module).main()
    except Exception as exc:  # noqa: BLE001 - sorted into the user's errors and bugs below
        message = user_error(exc, verb, positional)
        if message is None or debug:
            raise
        print(f"workbench {verb}: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    return 0


QUOTED = re.compile(r"\[[^\]]*\]|\{[^}]*\}|'[^']*'|\"[^\"]*\"")  # list, dict and string values
SWEEP_VALUE = re.compile(r",|\b(range|glob|choice|interval)\(")


def sweeps(args: list[str]) -> bool:
    """Whether the command line sweeps (``a=1,2``, ``range(..)``, ``--multirun``) or passes Hydra's
    own options (``--help``, ``hydra/launcher=...``): then there is no single config to check."""
    for a in args:
        key, _, value = a.partition("=")
        if a.startswith("-") or key.lstrip("+~").startswith("hydra/") or SWEEP_VALUE.search(QUOTED.sub("", value)):
            return True
    return False


def precheck(verb: str, args: list[str]) -> None:
    """Compose the verb's config from the command line and check it before Hydra makes a run folder:
    refuse ``+key`` that no structured node has, and check `record`'s run settings. Skipped for
    sweeps and Hydra's own options (each job is then checked as it runs)."""
    if sweeps(args):
        return
    from hydra import compose, initialize_config_dir

    from workbench.apps import CONF_DIR
    from workbench.experiment import register_configs

    register_configs()
    plain = [a for a in args if not a.startswith("hydra.")]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        try:
            cfg = compose(CONFIG_NAMES[verb], overrides=plain)
        except (ValueError, TypeError) as exc:
            from hydra.errors import HydraException
            from omegaconf.errors import OmegaConfBaseException

            if isinstance(exc, (HydraException, OmegaConfBaseException)):
                raise
            raise composition_error(plain, exc) from exc  # Hydra's plain ValueError, e.g. `cell=0`
    check_composed(verb, cfg, plain)


NOT_A_NAME = re.compile(r"[-+]?[0-9.eE_]+|true|false|null|\[.*\]|\{.*\}", re.IGNORECASE)


def composition_error(args: list[str], exc: Exception) -> ConfigError:
    """A ConfigError for an override Hydra refused with a plain ValueError (a group option that is a
    number, ``cell=0``), naming the override (the first group-like one, else the whole line)."""
    group_like = [a for a in args if "=" in a and "." not in a.split("=", 1)[0]
                  and NOT_A_NAME.fullmatch(a.split("=", 1)[1].strip())]
    key = group_like[0].split("=", 1)[0].lstrip("+~") if len(group_like) == 1 else " ".join(args)
    return ConfigError(key, f"{exc}; a config group's option is a name (e.g. cell=gantry)")


def check_composed(verb: str, cfg, args: list[str]) -> None:
    """``precheck``'s checks of a composed config: every interpolation resolves, no ``+key`` a
    structured node does not define, and `record`'s run settings (``workbench.record.recorder.check_run``)."""
    from omegaconf import OmegaConf

    OmegaConf.to_container(cfg, resolve=True)  # `x='${nope}'`: its error now, not in a worker

    for arg in args:
        if arg.startswith("+") and not arg.startswith("++"):
            key = arg[1:].split("=", 1)[0]
            parent_key, _, name = key.rpartition(".")
            parent = OmegaConf.select(cfg, parent_key) if parent_key else cfg
            schema = OmegaConf.get_type(parent) if OmegaConf.is_dict(parent) else None
            if schema is not None and dataclasses.is_dataclass(schema):
                fields = [f.name for f in dataclasses.fields(schema)]
                if name not in fields:
                    raise ConfigError(key, f"not a setting (the {schema.__name__} node has no {name!r}; "
                                           f"`+` adds keys only to free-form nodes){did_you_mean(name, fields)}")
    if verb == "record":
        from workbench.record.recorder import check_run

        check_run(cfg)


def user_error(exc: BaseException, verb: str, positional: str | None) -> str | None:
    """The message of an error in what the user gave, or None (a bug: its traceback is shown)."""
    from hydra.errors import HydraException, MissingConfigException
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

    if isinstance(exc, WorkbenchError):
        return str(exc)
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):  # e.g. Hydra's own files
        return f"{exc.filename or 'a file'}: {exc.strerror}; free some space and run it again"
    if isinstance(exc, MissingConfigException) and exc.options and exc.missing_cfg_file:
        from workbench.cli.help import INTERNAL_OPTIONS

        group, _, name = exc.missing_cfg_file.rpartition("/")
        options = [o for o in exc.options if o not in INTERNAL_OPTIONS]
        return f"{group}={name}: no such option; one of {', '.join(options)}{did_you_mean(name, options)}"
    cause = exc.__cause__ if isinstance(exc, HydraException) and exc.__cause__ is not None else exc
    if isinstance(cause, MissingMandatoryValue):
        key = getattr(cause, "full_key", "") or ""
        usage = f" (workbench {verb} {key.upper()})" if positional and key == positional else ""
        return f"{key}: a value is required{usage}"
    if isinstance(cause, OmegaConfBaseException):
        key = getattr(cause, "full_key", "") or getattr(cause, "key", "") or ""
        schema = getattr(cause, "object_type", None)
        first = str(cause).splitlines()[0]
        if "not in" in first and schema is not None and dataclasses.is_dataclass(schema):
            name = str(getattr(cause, "key", key))
            fields = [f.name for f in dataclasses.fields(schema)]
            return f"{key}: not a setting of {schema.__name__}{did_you_mean(name, fields)}"
        return f"{key}: {first}" if key and not first.startswith(str(key)) else first
    if isinstance(exc, ValueError) and str(exc).startswith("Only one of --run"):  # Hydra's own flags
        return str(exc)
    if isinstance(exc, HydraException):  # a malformed override, a config that cannot be found
        return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return None


def experiments_table() -> str:
    lines = ["| experiment | demo.name | presets (experiment=...) | verbs | what |", "|---|---|---|---|---|"]
    for exp in experiments().values():
        presets = ", ".join(exp.preset_names()) or "-"
        lines.append(f"| `{exp.name}` | `{exp.demo}` | {presets} | {', '.join(exp.verbs()) or '-'} | {exp.summary} |")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
