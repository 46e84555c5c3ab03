"""The seed 001 report section on a tiny real run: 2 recorded alignment-only demonstrations, the
skill learned from them, one recorded execution of its first action, and the report built from
those files (Fig. 7-9 analogues, Table I); plus Table I over a sweep's seeds, and the blocks of the
force constrained and glue actions (Fig. 10a, b, 11c, d) from actions fitted by `workbench learn`'s
fit_action on synthetic demonstration segments (a full demonstration takes ~2 min to record)."""

import json
import re
import shutil
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
import yaml

from workbench.report import build_report
from workbench.report.document import Figure, Heading, Table, to_markdown
from workbench.report.insertion import skill_action_blocks
from workbench.report.precision import EXEC_COLOR, SIM_COLOR, read_precision_evaluation, table1_blocks
from workbench.report.precision import sweep_blocks as precision_sweep
from workbench.report.sweep import sweep_blocks

from .conftest import background_run, markdown_tables as _tables, record_learn_evaluate

OVERRIDES = ("experiment=precision_align", "demos=2", "precision.full_demos=0", "record.rerun=false",
             "learn.seds_max_iter=100", "evaluate.executions=1", "evaluate.stages=1")
NUMBER = r"-?\d+\.\d+"
TARGET = (255, 0, 255)  # matplotlib's magenta: the target ξ* marker


@background_run
def precision_run(work: Path) -> Path:
    """Recorded, learned and evaluated for real by `workbench record / learn / evaluate` (about 30 s)."""
    return record_learn_evaluate(work, *OVERRIDES)


@pytest.fixture(scope="module")
def report(precision_run, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("precision_report")
    build_report(precision_run, out, keyframes=0)
    return out


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def _rgb(data: bytes) -> np.ndarray:
    return cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1].astype(int)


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
    assert table1[2][2:] == ["1.20", "3.30", "0.10", "0.90", "3.35", "0.15"]
    side = ev["table1"]["table"]["side"]["position_px"]["rms"]["mean"]
    if np.isfinite(side):
        assert re.fullmatch(rf"{NUMBER} ± {NUMBER}", table1[1][2]) and table1[1][2].startswith(f"{side:.2f}")
    outcomes = next(t for t in _tables(md) if t[0][:3] == ["run", "success", "outcome"])
    run = ev["executions"][0]
    assert outcomes[1][1] == ("yes" if run["success"] else "no") and outcomes[1][2] == run["outcome"]
    assert f"pose alignment: {steps} steps" in outcomes[1][3]
    assert "Epipolar consistency" in md


def test_no_precision_section_for_other_runs(recorded_run, tmp_path):
    build_report(recorded_run, tmp_path, keyframes=0)
    md = (tmp_path / "index.md").read_text()
    assert "Fig. 7" not in md and "Table I" not in md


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
    blocks = sweep_blocks(sweep)
    md = to_markdown(blocks)
    assert "## Table I over seeds" in md
    table = next(b for b in precision_sweep({"x": sorted(sweep.glob("[01]"))}) if isinstance(b, Table))
    assert table.rows[0][:3] == ["`x`", "2", "side"]
    assert table.rows[0][3] == f"{np.mean([1.0, 6.0]):.2f} ± {np.std([1.0, 6.0], ddof=1):.2f}"
    assert table.rows[2][0] == "paper (Table I)" and table.rows[2][3] == "1.20"
    assert precision_sweep({"x": [tmp_path]}) == []  # no precision evaluation.json: nothing


def _force_segments(index: int, name: str, depth_um: float, contact_um: float, peak_mN: float, n: int = 2) -> list:
    """``n`` demonstrations of a force constrained stage: manipulator 2 down ``depth_um`` (± 2 µm)
    in slowing steps, fz rising linearly to ``peak_mN`` over its last ``contact_um`` (SI units, as
    recorded), a little lateral force in contact."""
    from workbench.learn.segments import SkillSegment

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
    from workbench.learn.action_models import Action, fit_action

    params = SimpleNamespace(seed=0, ifds_components=3, fcm_components=2, coupled_components=3, seds_max_iter=100)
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
