"""`workbench learn [RUN]`: fit the models of a run (every job of a sweep) into <run>/models/, as
the run's experiment defines them (seed 000: one HMM, GMR and LWR model per skill; seed 001: the
skill's action instances)."""

from __future__ import annotations


from workbench.apps import hydra_app
from workbench.apps.stage import run_stage
from workbench.experiment import for_config, register_configs

register_configs()


def learn_run(run_dir, job):
    return for_config(job).learn(run_dir, job)


@hydra_app("stage")
def main(cfg) -> None:
    run_stage(cfg, "learn", learn_run, "models")


if __name__ == "__main__":
    main()
