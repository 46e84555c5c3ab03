"""Seed 000's sweep report section: BLEU over a sweep's jobs (synthetic AMP segments, evaluated in
this process)."""

import json

import yaml

from tests.helpers import amp_segments
from workbench.experiment import by_name
from workbench.experiments.amp_hmm.config import AmpEvaluateConfig as EvaluateConfig
from workbench.experiments.amp_hmm.config import AmpLearnConfig as LearnConfig
from workbench.experiments.amp_hmm.evaluation import evaluate
from workbench.experiments.amp_hmm.report import mean_std
from workbench.report.document import Table, to_markdown
from workbench.report.sweep import sweep_blocks


def test_sweep_aggregates_bleu_over_seeds(tmp_path):
    """Four jobs (seed 0, 1 x learn.n_states 4, 6): BLEU mean ± std per setting, skill and method."""
    sweep = tmp_path / "multirun_x"
    sweep.mkdir()
    (sweep / "multirun.yaml").write_text("{}\n")
    evs = {}
    for job, (n_states, seed) in enumerate([(4, 0), (4, 1), (6, 0), (6, 1)]):
        d = sweep / str(job)
        (d / ".hydra").mkdir(parents=True)
        (d / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"seed={seed}", f"learn.n_states={n_states}"]))
        (d / "run.json").write_text(json.dumps({"experiment": "amp_test", "seed": seed, "demos": []}))
        segs = [s for s in amp_segments(seed) if s.skill in ("grasp", "insert1")]
        ev = evaluate(segs, LearnConfig(n_states=n_states, n_iter=20), EvaluateConfig(leave_one_part_out=False),
                      seed, progress=False)
        if job == 0:
            ev["closed_loop"] = {"runs": [], "success_rate": 0.8}
        (d / "evaluation.json").write_text(json.dumps(ev))
        evs[(n_states, seed)] = ev
    blocks = sweep_blocks(sweep, by_name("amp_hmm"))
    table = next(b for b in blocks if isinstance(b, Table) and "closed-loop success [%]" in b.columns)
    assert table.columns == ["setting", "skill", "jobs", "hmm", "viterbi", "gmr", "lwr", "closed-loop success [%]"]
    want = mean_std([evs[(4, s)]["bleu"]["table"]["grasp"]["gmr"] for s in (0, 1)])
    assert ["`learn.n_states=4`", "grasp", "2"] == table.rows[0][:3] and table.rows[0][5] == want
    assert table.rows[0][-1] == "80 ± 0" and table.rows[1][:2] == ["", "insert1"]
    assert table.rows[2][:2] == ["`learn.n_states=6`", "grasp"] and table.rows[2][-1] == "-"
    assert "Skill sequences: BLEU over seeds" in to_markdown(blocks)
