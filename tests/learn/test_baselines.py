"""The GMR / LWR sequence baselines: against the skill HMM by BLEU, valid symbols, JSON persistence."""

import numpy as np
import pytest

from tests.helpers import grasp_demos
from workbench.eval.bleu import bleu
from workbench.learn.baselines import GMRSequence, LWRSequence
from workbench.learn.hmm import SkillHMM


def test_methods_rank_as_in_the_paper_on_structured_demos():
    demos = grasp_demos()
    scores = {type(m).__name__: bleu(m.fit(demos).generate(11), demos)
              for m in (SkillHMM(random_state=0), GMRSequence(35, random_state=0), LWRSequence(1.0))}
    assert scores["SkillHMM"] > max(scores["GMRSequence"], scores["LWRSequence"])


@pytest.mark.parametrize("model", [GMRSequence(13, random_state=0), LWRSequence(0.8)])
def test_baselines_generate_valid_symbols_and_round_trip(model, tmp_path):
    demos = grasp_demos()
    seq = model.fit(demos).generate(12)
    assert len(seq) == 12 and all(1 <= s <= 12 for s in seq) and seq[0] == 12
    model.save(tmp_path / "m.json")
    assert type(model).load(tmp_path / "m.json").generate(12) == seq


def test_gmr_components_are_capped_by_the_data():
    m = GMRSequence(35, random_state=0).fit([[1, 2, 3], [1, 2, 3]])
    assert m.n_components_ == 3
    assert np.allclose(m.predict([0, 1, 2]), [1, 2, 3], atol=0.05)
