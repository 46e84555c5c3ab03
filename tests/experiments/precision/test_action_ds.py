"""Seed 001's action models with either DS learner (`learn.ds: seds | lpvds`): a force constrained
stage fitted by fit_action on synthetic segments, saved and loaded as a skill, stepped; a skill saved
before learn.ds existed (its DS in seds.json) still loads; a bad learn.ds is named."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from workbench.experiments.precision.action_models import fit_action, load_skill, save_skill
from workbench.experiments.precision.segments import SkillSegment
from workbench.learn.lpvds import LPVDS
from workbench.learn.seds import SEDS


def _segments(n: int = 3) -> list[SkillSegment]:
    """``n`` demonstrations of a force constrained descent (SI units, as recorded)."""
    out = []
    for d in range(n):
        s = np.linspace(0, 1, 25 + 2 * d)
        z = -(150.0 + 3 * d) * (1 - (1 - s) ** 1.5)  # µm, slowing down
        x = (4.0 - d) * (1 - s) ** 2
        m = np.c_[x, 0.5 * x, z] * 1e-6 + [0.01, 0.02, 0.15]
        f = np.c_[0 * s, 0 * s, 40.0 * s ** 3] * 1e-3
        out.append(SkillSegment(d, 2, "descent", "force_constrained", ("m2",), ("m", "f"), {"1": "needle"},
                                {"m": m, "f": f}))
    return out


def _cfg(ds: str) -> SimpleNamespace:
    return SimpleNamespace(seed=0, ds=ds, ifds_components=3, fcm_components=2, coupled_components=2,
                           coupled_covariance="paper", seds_max_iter=50)


@pytest.mark.parametrize("ds, cls", [("seds", SEDS), ("lpvds", LPVDS)])
def test_the_action_models_learn_either_ds_and_load_it_back(ds, cls, tmp_path):
    action = fit_action(2, _segments(), _cfg(ds))
    assert type(action.ds) is cls and action.ds.is_stable() and action.ds.n_components == 2
    x0 = np.array([[3.0, 1.5, 150.0]])  # µm from the target
    path = [x0]
    for _ in range(60):
        path.append(action.ds.step(path[-1]))
    assert np.linalg.norm(path[-1]) < 0.1 * np.linalg.norm(x0)  # steps to the target
    save_skill([action], tmp_path / "skill")
    assert (tmp_path / "skill" / "action_02" / "ds.json").is_file()
    back = load_skill(tmp_path / "skill")[0]
    assert type(back.ds) is cls
    np.testing.assert_array_equal(back.ds.step(x0), action.ds.step(x0))


def test_a_skill_saved_with_seds_json_still_loads(tmp_path):
    action = fit_action(2, _segments(), _cfg("seds"))
    d = save_skill([action], tmp_path / "skill") / "action_02"
    (d / "ds.json").rename(d / "seds.json")
    back = load_skill(tmp_path / "skill")[0]
    assert type(back.ds) is SEDS and np.array_equal(back.ds.A_, action.ds.A_)


def test_a_bad_learner_is_named():
    with pytest.raises(ValueError, match=r"^learn\.ds: expected one of \('seds', 'lpvds'\), got 'gmr'"):
        fit_action(2, _segments(), _cfg("gmr"))
