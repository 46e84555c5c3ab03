"""`workbench evaluate [RUN]`: evaluate a run (every job of a sweep) as its experiment defines it,
into <run>/evaluation.json (seed 000: BLEU of every skill's generated sequences, leave-one-part-out
and the closed loop; seed 001: executions by Algorithm 2 and Table I, or the insertion study).

Models are <run>/models/ when `workbench learn` fitted them with the same settings; otherwise
they are fitted (and saved there) first."""

from __future__ import annotations


from workbench.apps import hydra_app
from workbench.apps.stage import run_stage
from workbench.experiment import for_config, register_configs

register_configs()


def evaluate_run(run_dir, job):
    return for_config(job).evaluate(run_dir, job)


@hydra_app("stage")
def main(cfg) -> None:
    run_stage(cfg, "evaluate", evaluate_run, "evaluation")


if __name__ == "__main__":
    main()
