"""Hydra entry points, one per `workbench` verb."""

from __future__ import annotations

import functools
from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")


def hydra_app(config_name: str):
    """``hydra.main`` on ``conf/<config_name>.yaml`` for a workbench app: an exception of a single
    run is caught in the task function and raised again after Hydra has returned, so it reaches the
    caller (`workbench.cli.run_app`, which prints it as one line) and Hydra's job runner never prints
    its "Error executing job with overrides" above it. A ``--multirun`` job's exception is left to
    Hydra, whose line then names the job that failed."""
    import hydra
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    def decorate(task):
        failures: list[Exception] = []

        @functools.wraps(task)
        def job(cfg):
            try:
                return task(cfg)
            except Exception as exc:
                if HydraConfig.get().mode != RunMode.RUN:
                    raise
                failures.append(exc)
                return None

        run = hydra.main(config_path=CONF_DIR, config_name=config_name, version_base="1.3")(job)

        @functools.wraps(task)
        def main() -> None:
            failures.clear()
            run()
            if failures:
                raise failures.pop()

        return main

    return decorate
