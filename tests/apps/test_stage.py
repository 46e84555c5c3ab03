"""The stage apps' settings (`workbench learn` / `evaluate`): the run's recorded config merged with
the command line."""

from omegaconf import OmegaConf

from tests.conftest import make_config
from workbench.apps.stage import job_config


def test_job_config_merges_recorded_and_command_line(tmp_path):
    (tmp_path / ".hydra").mkdir()
    (tmp_path / ".hydra" / "config.yaml").write_text(OmegaConf.to_yaml(make_config("seed=7", "learn.n_states=5")))
    stage = make_config("learn.max_jump=1", "evaluate.bleu_order=2", name="stage")
    job = job_config(tmp_path, stage, ["run=x", "learn.max_jump=1", "+evaluate.bleu_order=2"])
    assert (job.seed, job.learn.n_states, job.learn.max_jump, job.evaluate.bleu_order) == (7, 5, 1, 2)
    assert job.evaluate.smoothing == "exp" and job.cell.name == "gantry"
