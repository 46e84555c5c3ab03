"""`workbench teleop cell=precision|modular`: demonstrate at the keyboard console, live in Rerun;
`workbench teleop replay=<recording.mcap | keys.txt>`: feed recorded keys back, headless.

The experiment of ``demo.name`` supplies its teleoperation parts (``Experiment.teleop()``, a
``TeleopKit``); this app hands them to the session and the console."""

from __future__ import annotations

import os
import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from omegaconf import OmegaConf

from workbench.apps import hydra_app
from workbench.errors import ConfigError
from workbench.experiment import TeleopKit, for_config, register_configs, structured
from workbench.record.rundir import RunDir
from workbench.teleop.live import LiveView
from workbench.teleop.session import TeleopSession, replay_source

register_configs()


def _summary(run: dict, out: Path) -> None:
    print(f"{len(run['demos'])} demonstrations in {out}")
    for d in run["demos"]:
        print(f"  {d['outcome']:11s} {d['mcap']}")
    if run["demos"]:
        print(f"learn: workbench learn run={out}    view: workbench view {run['demos'][-1]['rrd']}")


def teleop_kit(cfg) -> TeleopKit:
    """The teleoperation parts of ``cfg.demo.name``'s experiment."""
    kit = for_config(cfg).teleop()
    if kit is None:
        raise ConfigError("demo.name", f"experiment {cfg.demo.name!r} cannot be demonstrated at the console")
    return kit


def replay(cfg, out: Path) -> dict:
    """The keys of a recording (on its recorded config, as demo number it had) or of a key script."""
    source = replay_source(cfg.teleop.replay, teleop_kit(cfg))
    if source["config"] is not None:  # the recording's own settings, so the same keys do the same
        job = structured(OmegaConf.create(source["config"]))
        job.teleop.replay, job.teleop.live = cfg.teleop.replay, cfg.teleop.live
        cfg = job
    RunDir(out).write_config(OmegaConf.to_yaml(cfg, resolve=True))  # the run's config, as `workbench learn` reads it
    live = LiveView(cfg.teleop) if cfg.teleop.live == "connect" else None  # a replay runs headless
    with TeleopSession(cfg, out, teleop_kit(cfg), first_demo=source["demo"], selection=source["selection"],
                       live=live.url if live else "") as session:
        for key in source["keys"]:
            session.put(key)
        session.put(None)
        run = session.run()
    status = session.last_demo_status
    if status:
        print("final state: " + "; ".join(f"{m} " + " ".join(f"{a}={v:.4f}" for a, v in axes.items())
                                          for m, axes in status["axes"].items()))
    return run


def console(cfg, out: Path) -> dict:
    from workbench.teleop.console import TeleopConsole  # deferred: Textual loads only for the console, not a replay

    kit = teleop_kit(cfg)
    live = LiveView(cfg.teleop)
    print(live.describe(), flush=True)
    failure: list[BaseException] = []
    with TeleopSession(cfg, out, kit, live=live.url) as session, _stdout_to(out / "console.log"):
        app = TeleopConsole(session, live.describe(), kit)  # it draws on stderr
        _run_console(app, session, failure)
    live.close()
    if failure:
        raise failure[0]
    return session.run_info


def _run_console(app, session, failure: list) -> None:
    """The console in this thread, the session in another; however the console ends (quit, Ctrl-C,
    a crash), the session then gets the end of its input, so the demonstration under way is kept."""

    def work():
        try:
            session.run()
        except BaseException as exc:  # noqa: BLE001 - shown after the console closes
            failure.append(exc)
        finally:
            app.call_from_thread(app.exit) if app.is_running else None

    worker = threading.Thread(target=work, name="workbench-teleop")
    previous = signal.signal(signal.SIGTERM, lambda *_: session.put(None))  # ends as a quit does
    worker.start()
    try:
        app.run()
    finally:
        session.put(None)
        worker.join()
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def _stdout_to(path: Path):
    """The process's stdout (file descriptor 1: PyBullet's C warnings) into a file, so nothing
    writes over the console."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(path, "ab") as log:
        os.dup2(log.fileno(), 1)
        try:
            yield
        finally:
            sys.stdout.flush()
            os.dup2(saved, 1)
            os.close(saved)



@hydra_app("teleop")
def main(cfg) -> None:
    out = Path(HydraConfig.get().runtime.output_dir)
    try:
        run = replay(cfg, out) if cfg.teleop.replay else console(cfg, out)
    except KeyboardInterrupt:
        print(f"\ninterrupted: the files in {out} are finalized up to the interrupt", file=sys.stderr)
        raise SystemExit(130)
    _summary(run, out)


if __name__ == "__main__":
    main()
