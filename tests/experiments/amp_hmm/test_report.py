"""Seed 000's sweep report section: BLEU over a sweep's jobs (synthetic AMP segments, evaluated in
this process)."""

import json

import numpy as np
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
        ev = evaluate(segs, LearnConfig(n_states=n_states, n_iter=20, n_init=2),
                      EvaluateConfig(leave_one_part_out=job < 2, variants={}), seed, progress=False)
        if job == 0:
            ev["closed_loop"] = {"runs": [], "success_rate": 0.8}
        (d / "evaluation.json").write_text(json.dumps(ev))
        evs[(n_states, seed)] = ev
    blocks = sweep_blocks(sweep, by_name("amp_hmm"))
    md = to_markdown(blocks)
    tables = [b for b in blocks if isinstance(b, Table)][2:]  # after the generic sweep tables
    fixed, adaptive, paper, paper_adaptive, lopo, lopo_adaptive, loop = tables
    for table in tables[:-1]:
        assert table.columns == ["setting", "skill", "jobs", "hmm", "viterbi", "gmr", "lwr"]
    want = mean_std([evs[(4, s)]["bleu"]["table"]["grasp"]["gmr"] for s in (0, 1)])
    assert ["`learn.n_states=4`", "grasp", "2"] == fixed.rows[0][:3] and fixed.rows[0][5] == want
    assert fixed.rows[1][:2] == ["", "insert1"] and fixed.rows[2][:2] == ["`learn.n_states=6`", "grasp"]
    assert adaptive.rows[0][3] == mean_std([evs[(4, s)]["bleu"]["adaptive"]["grasp"]["hmm"] for s in (0, 1)])
    assert paper.rows[0][3] == mean_std([evs[(4, s)]["bleu"]["paper"]["grasp"]["hmm"] for s in (0, 1)])
    assert paper_adaptive.rows[0][3] == mean_std([evs[(4, s)]["bleu"]["paper_adaptive"]["grasp"]["hmm"] for s in (0, 1)])
    # leave one part out: the mean over held-out parts, per job, then mean ± std over the jobs (n_states=4 only)
    per_job = [np.mean([r["hmm"] for r in evs[(4, s)]["leave_one_part_out"]["grasp"].values()]) for s in (0, 1)]
    assert lopo.rows[0][:3] == ["`learn.n_states=4`", "grasp", "2"] and lopo.rows[0][3] == mean_std(per_job)
    assert all(row[0] != "`learn.n_states=6`" for row in lopo.rows + lopo_adaptive.rows)
    assert loop.columns[2:4] == ["success as generated [%]", "fine-tuned [%]"]
    assert loop.rows[0][:3] == ["`learn.n_states=4`", "1", "80 ± 0"] and loop.rows[1][1:3] == ["0", "-"]
    assert "Skill sequences: BLEU over seeds" in md and "adaptive order" in md
