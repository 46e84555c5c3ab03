"""`workbench learn [RUN]`: fit one HMM, GMR and LWR model per skill on a run's segments
(every job of a sweep): <run>/models/<skill>/{hmm,gmr,lwr}.json and models/skills.json."""

from __future__ import annotations

from pathlib import Path

import hydra

from ..config import register
from . import CONF_DIR

register()


def learn_run(run_dir: Path, job) -> Path:
    """Fit and save the models of one run; returns its models directory."""
    if job.demo.name == "precision":  # seed 001: action instances of the skill's stages
        from ..learn.precision import learn_skill

        return learn_skill(run_dir, job)
    from ..amp.segment import run_segments
    from ..learn.skills import describe, fit_skills, missing, save_models, settings

    segments = run_segments(run_dir)
    models = fit_skills(segments, job.learn, int(job.seed))
    for skill in missing(models):
        print(f"  {skill}: skipped, no successful segment of it in {run_dir}")
    if not models:
        raise SystemExit(f"{run_dir}: no skill has a successful segment; nothing to learn")
    data = describe(segments)
    out = Path(run_dir) / "models"
    save_models(models, out, data, seed=int(job.seed), learn=settings(job.learn))
    for skill, by_method in models.items():
        print(f"  {skill}: {data[skill]['segments']} segments of parts {', '.join(data[skill]['parts'])}, "
              f"generated length {data[skill]['length']}, HMM {by_method['hmm'].n_states} states, "
              f"GMR {by_method['gmr'].n_components_} components")
    return out


@hydra.main(config_path=CONF_DIR, config_name="stage", version_base="1.3")
def main(cfg) -> None:
    from .stage import run_stage

    run_stage(cfg, "learn", learn_run, "models")


if __name__ == "__main__":
    main()
