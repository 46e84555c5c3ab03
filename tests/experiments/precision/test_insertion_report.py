"""The report blocks of the force constrained and glue actions (Fig. 10a, b, 11c, d), from actions fitted
by `workbench learn`'s fit_action on synthetic demonstration segments (a full demonstration takes ~2 min
to record); and no insertion.csv for other runs."""

import re
from types import SimpleNamespace

import numpy as np
import pytest

from tests.helpers import TARGET, png_size as _png_size, rgb as _rgb
from workbench.experiment import for_run
from workbench.experiments.precision.insertion_report import CSV, skill_action_blocks
from workbench.report import build_report
from workbench.report.document import Figure, Heading, to_markdown


def _force_segments(index: int, name: str, depth_um: float, contact_um: float, peak_mN: float, n: int = 2) -> list:
    """``n`` demonstrations of a force constrained stage: manipulator 2 down ``depth_um`` (± 2 µm)
    in slowing steps, fz rising linearly to ``peak_mN`` over its last ``contact_um`` (SI units, as
    recorded), a little lateral force in contact."""
    from workbench.experiments.precision.segments import SkillSegment

    out = []
    for d in range(n):
        depth = depth_um + 2.0 * d
        z = -depth * (1 - (1 - np.linspace(0, 1, 30 + 3 * d)) ** 1.5)  # µm
        pen = np.clip(z[-1] + contact_um - z, 0, None) / contact_um  # 0 .. 1 in contact
        m = np.c_[np.zeros_like(z), np.zeros_like(z), z] * 1e-6 + [0.01, 0.02, 0.15]
        f = np.c_[-0.02 * peak_mN * pen, 0.01 * peak_mN * pen, peak_mN * pen] * 1e-3
        out.append(SkillSegment(d, index, name, "force_constrained", ("m2",), ("m", "f"), {"1": "needle"},
                                {"m": m, "f": f}))
    return out


@pytest.fixture(scope="module")
def force_blocks() -> dict:
    """skill_action_blocks of the needle descent, the compliant insertion, a move out and a glue
    action, fitted as `workbench learn` fits them."""
    from workbench.experiments.precision.action_models import Action, fit_action

    params = SimpleNamespace(seed=0, ifds_components=3, fcm_components=2, coupled_components=3, coupled_covariance="paper", ds="seds",
                             seds_max_iter=100)
    stages = {6: _force_segments(6, "needle descent", 190.0, 15.0, 50.0),
              1: _force_segments(1, "compliant insertion", 400.0, 120.0, 40.0),
              3: _force_segments(3, "move out", -300.0, 1.0, 0.0)}
    out = {}
    for index, segs in stages.items():
        action = fit_action(index, segs, params)
        out[action.name] = (action, skill_action_blocks(action, segs))
    glue = Action(7, "glue dispensing", "glue", ["glue"], params={"volume": 10.0, "demos": [0, 1]})
    out["glue dispensing"] = (glue, skill_action_blocks(glue, []))
    return out


def _vec1(values) -> str:
    return "[" + ", ".join(f"{v:.1f}" for v in values) + "]"


def test_force_action_figures(force_blocks):
    """Fig. 11(c, d) for the needle descent, Fig. 10(a, b) for the compliant insertion, neutral
    titles for a move out: a heading, the target / contact line and the two figures each."""
    md = to_markdown([b for _, blocks in force_blocks.values() for b in blocks])
    assert "Fig. 11" in md and "Fig. 11(c)" in md and "Fig. 11(d)" in md and "Fig. 10(a)" in md
    for name, files, heading in (
            ("needle descent", ("precision_fig11c_06.png", "precision_fig11d_06.png"), "Fig. 11c, d"),
            ("compliant insertion", ("precision_fig10a_01.png", "precision_fig10b_01.png"), "Fig. 10a, b"),
            ("move out", ("precision_force_motion_03.png", "precision_force_coupled_03.png"),
             "force constrained motion")):
        action, blocks = force_blocks[name]
        assert blocks[0] == Heading(f"{name}: learning ({heading})")
        figures = [b for b in blocks if isinstance(b, Figure)]
        assert [f.name for f in figures] == list(files)  # motion, coupled force; no stiffness profile here
        for fig, marker in zip(figures, (TARGET, None)):
            w, h = _png_size(fig.png)
            assert w > 600 and h > 250, fig.name
            rgb = _rgb(fig.png)
            assert (rgb.min(axis=2) < 200).mean() > 0.01, f"{fig.name}: nearly blank"
            if marker is not None:
                assert (np.abs(rgb - np.array(marker)).max(axis=2) < 40).sum() > 20, f"{fig.name}: no target"
        line = blocks[1].text
        assert line.startswith(f"{name}: learned target ξm* = {_vec1(action.target)} µm")
    descent = force_blocks["needle descent"][1][1].text
    assert abs(force_blocks["needle descent"][0].target[2] + 191.0) < 1e-6  # the demos' mean end
    m = re.search(r"the GMR mean \|f\| exceeds 5 mN at \|\|ξm − ξm\*\|\| below (\d+) µm "
                  r"\((\d+\.\d) mN at ξm\*\), the demonstrations' \|f\| first at (\d+) µm \(2 of 2 demos\)", descent)
    assert m and 5 <= int(m[1]) <= 25 and 35 < float(m[2]) < 65 and 10 <= int(m[3]) <= 15, descent
    assert "paper: ξm* = [0, 0, −190] µm" in descent
    assert "no contact learned" in force_blocks["move out"][1][1].text
    (glue,) = force_blocks["glue dispensing"][1]
    assert "glue dispensing (action 8, glue): dispenses 10.0 nl of glue" in glue.text


def test_other_runs_get_no_csv(recorded_run, tmp_path):
    build_report(recorded_run, tmp_path, keyframes=0, experiment=for_run(recorded_run))
    assert (tmp_path / "index.html").is_file() and not (tmp_path / CSV).exists()
