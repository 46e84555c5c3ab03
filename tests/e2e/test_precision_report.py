"""The seed 001 report section on a tiny real run: 2 recorded alignment-only demonstrations, the
skill learned from them, one recorded execution of its first action (`workbench record / learn /
evaluate`, in the background), and the report built from those files (Fig. 7-9 analogues, Table I);
plus Table I over a sweep's seeds."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from tests.conftest import background_run, markdown_tables as _tables, record_learn_evaluate
from tests.helpers import TARGET, png_size as _png_size, rgb as _rgb
from workbench.experiment import by_name, for_run
from workbench.experiments.precision.report import EXEC_COLOR, SIM_COLOR, read_precision_evaluation, table1_blocks
from workbench.experiments.precision.report import sweep_blocks as precision_sweep
from workbench.report import build_report
from workbench.report.document import Table, to_markdown
from workbench.report.sweep import sweep_blocks

pytestmark = pytest.mark.slow

OVERRIDES = ("experiment=precision_align", "demos=2", "precision.full_demos=0", "record.rerun=false",
             "learn.seds_max_iter=100", "evaluate.executions=1", "evaluate.stages=1")
NUMBER = r"-?\d+\.\d+"


@background_run
def precision_run(work: Path) -> Path:
    """Recorded, learned and evaluated for real by `workbench record / learn / evaluate` (about 30 s)."""
    return record_learn_evaluate(work, *OVERRIDES)


@pytest.fixture(scope="module")
def report(precision_run, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("precision_report")
    build_report(precision_run, out, keyframes=0, experiment=for_run(precision_run))
    return out


def test_segmentation_and_actions(report):
    md = (report / "index.md").read_text()
    assert "## Skill segmentation (Fig. 7)" in md and "## Learned actions" in md
    tables = _tables(md)
    seg = next(t for t in tables if t[0][:3] == ["stage", "name", "action class"])
    assert seg[1][:4] == ["1", "pose alignment", "image_feature_guided", "m1, m3"]
    assert seg[1][5] == "0–1 (2)" and re.match(r"\d+\.\d ± \d+\.\d", seg[1][6])
    assert len(seg) == 2  # alignment-only demos: one stage
    assert "have the same stage sequence" in md
    actions = next(t for t in tables if t[0][:3] == ["action", "name", "class"])
    assert actions[1][1] == "pose alignment" and actions[1][6] == "3" and actions[1][7] in ("yes", "NO")
    assert re.fullmatch(rf"\[{NUMBER}, {NUMBER}, {NUMBER}\] px", actions[1][5])


def test_fig8(report):
    md = (report / "index.md").read_text()
    assert "## pose alignment: learning (Fig. 8)" in md
    m = re.search(r"\*\*(\d+) of 20 converge\*\*", md)
    assert m and 0 <= int(m[1]) <= 20
    rollouts = next(t for t in _tables(md) if t[0][:2] == ["#", "demo"])
    assert len(rollouts) == 3 and all(re.fullmatch(NUMBER, r[5]) for r in rollouts[1:])
    assert re.search(rf"At \|\|ξ - ξ\*\|\| = 0 the inference gives \[{NUMBER}, {NUMBER}\]°", md)
    for name, marker in (("precision_fig8a_00.png", TARGET), ("precision_fig8b_00.png", TARGET),
                         ("precision_fig8c_00.png", None)):
        data = (report / "figures" / name).read_bytes()
        w, h = _png_size(data)
        assert w > 600 and h > 300, name
        rgb = _rgb(data)
        assert (rgb.min(axis=2) < 200).mean() > 0.01, f"{name}: nearly blank"
        if marker is not None:
            assert (np.abs(rgb - np.array(marker)).max(axis=2) < 40).sum() > 20, f"{name}: no target marked"
        assert f"figures/{name}" in md


def test_fig9_and_table1(report, precision_run):
    md = (report / "index.md").read_text()
    ev = read_precision_evaluation(precision_run)
    assert ev is not None and len(ev["executions"]) == 1
    assert "## Pose alignment: execution (Fig. 9)" in md
    for name, color in (("precision_fig9a.png", SIM_COLOR), ("precision_fig9b.png", EXEC_COLOR)):
        data = (report / "figures" / name).read_bytes()
        w, h = _png_size(data)
        assert w > 600 and h > 250, name
        rgb = _rgb(data)
        assert rgb.std() > 20 and len(np.unique(rgb.reshape(-1, 3), axis=0)) > 1000, name  # camera images
        drawn = (np.abs(rgb - np.array(color)).max(axis=2) < 40).sum()
        assert drawn > 20, f"{name}: no trajectory drawn in {color}"
    steps = ev["executions"][0]["actions"][0]["steps"]
    if steps >= 2:  # a reference exists from step 1 on
        assert (report / "figures" / "precision_fig9c.png").is_file()
        assert (report / "figures" / "precision_fig9d.png").is_file()
    assert "## Table I: tracking errors of the pose alignment execution" in md
    table1 = next(t for t in _tables(md) if t[0][:2] == ["view", ""])
    assert [r[:2] for r in table1[1:]] == [["side", "ours (n = 1)"], ["", "paper"], ["mid", "ours (n = 1)"],
                                          ["", "paper"]]
    # the paper's px, its µm (a range: 3.45 µm pixels behind a 0.7-4.5x microscope), its degrees
    assert table1[2][2:] == ["1.20", "3.30", "0.10", "0.9–5.9", "2.5–16.3", "0.1–0.5", "0.90", "3.35", "0.15"]
    side = ev["table1"]["table"]["side"]["position_px"]["rms"]["mean"]
    if np.isfinite(side):
        assert re.fullmatch(rf"{NUMBER} ± {NUMBER}", table1[1][2]) and table1[1][2].startswith(f"{side:.2f}")
        # µm = px times the side view's object-space pixel (24 µm at 91 mm)
        run = ev["table1"]["runs"][0]["side"]
        assert run["pixel_um"] == pytest.approx(23.8, abs=0.5)
        assert run["position_um"]["max"] == pytest.approx(run["position_px"]["max"] * run["pixel_um"], rel=0.02)
    outcomes = next(t for t in _tables(md) if t[0][:3] == ["run", "success", "outcome"])
    run = ev["executions"][0]
    assert outcomes[1][1] == ("yes" if run["success"] else "no") and outcomes[1][2] == run["outcome"]
    assert f"pose alignment: {steps} steps" in outcomes[1][3]
    assert "Epipolar consistency" in md


def test_sweep_table1(precision_run, tmp_path):
    """Two jobs (seeds) of one setting: Table I as mean ± std over them, beside the paper's."""
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "multirun.yaml").write_text("{}")
    ev = json.loads((precision_run / "evaluation.json").read_text())
    for i, scale in enumerate((1.0, 3.0)):
        job = sweep / str(i)
        (job / ".hydra").mkdir(parents=True)
        (job / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"seed={i}", "evaluate.position_gain=0.5"]))
        shutil.copy(precision_run / "run.json", job / "run.json")
        t = json.loads(json.dumps(ev))
        for view in ("side", "mid"):
            for q in ("position_px", "direction_deg"):
                for f in ("rms", "max", "final"):
                    t["table1"]["table"][view][q][f]["mean"] = scale * (1 + i)
        (job / "evaluation.json").write_text(json.dumps(t))
    blocks = sweep_blocks(sweep, by_name("precision"))
    md = to_markdown(blocks)
    assert "## Table I over seeds" in md
    table = next(b for b in precision_sweep({"x": sorted(sweep.glob("[01]"))}) if isinstance(b, Table))
    assert table.rows[0][:3] == ["`x`", "2", "side"]
    assert table.rows[0][3] == f"{np.mean([1.0, 6.0]):.2f} ± {np.std([1.0, 6.0], ddof=1):.2f}"
    assert table.rows[2][0] == "paper (Table I)" and table.rows[2][3] == "1.20"
    assert precision_sweep({"x": [tmp_path]}) == []  # no precision evaluation.json: nothing


def test_no_force_figures_and_glue_volume_in_executions(report, precision_run):
    """The alignment-only run has no force constrained action: no Fig. 10 / 11 blocks; a glue
    action's outcome in evaluation.json shows its dispensed volume in the executions table."""
    md = (report / "index.md").read_text()
    assert "Fig. 11" not in md and "Fig. 10" not in md
    figures = report / "figures"
    assert not [*figures.glob("precision_fig1[01]*"), *figures.glob("precision_force_*")]
    ev = json.loads((precision_run / "evaluation.json").read_text())
    ev["executions"][0]["actions"].append({"index": 7, "name": "glue dispensing", "ok": True, "steps": 1,
                                           "volume_nl": 10.0})
    outcomes = next(t for t in _tables(to_markdown(table1_blocks(ev))) if t[0][:3] == ["run", "success", "outcome"])
    assert "; glue dispensing: 1 steps, 10.0 nl" in outcomes[1][3]
