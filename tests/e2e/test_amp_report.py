"""`workbench learn` / `workbench evaluate` (subprocesses) on a run of real MCAP recordings (written by
the recording writer from seeded AMP sequences), and the report sections they feed."""

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from omegaconf import OmegaConf

from tests.conftest import VENV_BIN, make_config
from tests.helpers import amp_segments
from workbench.experiment import for_run
from workbench.experiments.amp_hmm import MOTION_NAMES
from workbench.experiments.amp_hmm.report import amp_blocks
from workbench.record.manifest import build_manifest
from workbench.record.writer import Writer
from workbench.report import build_report
from workbench.report.document import to_markdown

pytestmark = pytest.mark.slow

RECORDED = ("learn.n_states=6", "learn.n_iter=30", "evaluate.closed_loop_seeds=0")  # the run's own settings


def _payload(index, seg, motion, start, end):
    return {"index": index, "line": index + 1, "source": "scripts/x.amp", "motion": motion,
            "name": MOTION_NAMES[motion].split("(")[0], "args": {}, "start": start, "end": end,
            "outcome": seg.outcome, "skill": seg.skill, "part": seg.part, "result": {}, "error": ""}


def write_run(out: Path, segments, overrides=RECORDED, seed: int = 0) -> Path:
    """A run directory as `workbench record` leaves it: run.json, .hydra/config.yaml, demo_NNN.mcap
    holding each demo's /amp/instruction messages."""
    config_yaml = OmegaConf.to_yaml(make_config(f"seed={seed}", "demo=amp", *overrides))
    (out / ".hydra").mkdir(parents=True)
    (out / ".hydra" / "config.yaml").write_text(config_yaml)
    (out / ".hydra" / "overrides.yaml").write_text(yaml.safe_dump([f"seed={seed}", *overrides]))
    demos = []
    with Writer(queue_size=16) as writer:
        for demo in sorted({s.demo for s in segments}):
            mcap = out / f"demo_{demo:03d}.mcap"
            writer.open([dict(type="mcap", path=str(mcap), config_yaml=config_yaml,
                              manifest=build_manifest(config_yaml, seed, demo, "amp_test"))])
            index, t = 0, 0.0
            mine = [s for s in segments if s.demo == demo]
            for seg in mine:
                for motion in seg.motions:
                    writer.put("/amp/instruction", int((t + 0.5) * 1e9), index,
                               _payload(index, seg, motion, t, t + 0.5))
                    index, t = index + 1, t + 0.5
            writer.close_files()
            demos.append({"demo": demo, "outcome": "success", "part": mine[0].part, "mcap": str(mcap)})
    (out / "run.json").write_text(json.dumps({"experiment": "amp_test", "seed": seed, "demos": demos}))
    return out


def _run(*args, timeout=300):
    out = subprocess.run([str(VENV_BIN / "workbench"), *args], capture_output=True, text=True, timeout=timeout)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


@pytest.fixture(scope="module")
def evaluated_run(tmp_path_factory):
    """A run after `workbench learn` and `workbench evaluate` (the command line overriding one learn
    setting; closed loop off)."""
    run = write_run(tmp_path_factory.mktemp("amp_run"), amp_segments(seed=0))
    learned = _run("learn", str(run), "learn.max_jump=2")
    assert "command-line overrides: learn.max_jump" in learned and f"models in {run / 'models'}" in learned
    evaluated = _run("evaluate", str(run), "learn.max_jump=2")
    assert "fitting them" not in evaluated  # models/ match the settings: reused
    assert f"evaluation in {run / 'evaluation.json'}" in evaluated
    return run


def test_apps_use_the_recorded_settings_and_the_command_line_wins(evaluated_run):
    index = json.loads((evaluated_run / "models" / "skills.json").read_text())
    assert index["learn"]["n_states"] == 6 and index["learn"]["n_iter"] == 30  # recorded
    assert index["learn"]["max_jump"] == 2  # command line (the default is 1)
    for skill in ("grasp", "handover", "alignment", "insert1", "insert2"):
        assert all((evaluated_run / "models" / skill / f"{m}.json").is_file() for m in ("hmm", "gmr", "lwr"))
        assert json.loads((evaluated_run / "models" / skill / "hmm.json").read_text())["params"]["max_jump"] == 2
    ev = json.loads((evaluated_run / "evaluation.json").read_text())
    assert ev["learn"] == index["learn"] and "closed_loop" not in ev
    assert set(ev["bleu"]["table"]) == set(index["skills"]) and ev["leave_one_part_out"]["grasp"]


def test_report_has_the_amp_sections(evaluated_run, tmp_path):
    page = build_report(evaluated_run, tmp_path, keyframes=0, experiment=for_run(evaluated_run))
    md, html = (tmp_path / "index.md").read_text(), page.read_text()
    ev = json.loads((evaluated_run / "evaluation.json").read_text())
    assert ev["bleu"]["settings"] in md
    assert ("| skill | demos | distinct sequences | length | hmm (order 4 / adaptive) | viterbi (order 4 / adaptive) "
            "| gmr (order 4 / adaptive) | lwr (order 4 / adaptive) | paper (Fig. 9) |") in md
    b = ev["bleu"]
    grasp, adaptive = b["table"]["grasp"], b["adaptive"]["grasp"]
    assert (f"| grasp | 6 | {b['distinct']['grasp']} | {b['lengths']['grasp']} | {grasp['hmm']:.3f} / "
            f"{adaptive['hmm']:.3f} | {grasp['viterbi']:.3f} / {adaptive['viterbi']:.3f} |") in md
    assert "| hmm | " + " ".join(map(str, ev["bleu"]["generated"]["grasp"]["hmm"])) in md
    assert "12 5 2 2 3 1 5 1 1 1 5" in md  # the paper's grasp sequence beside ours
    assert "Leave one part out" in md and "| grasp | p3 | 2 | 4 |" in md
    assert "Closed loop" not in md and "HMM options beside the default" in md
    figures = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    expected = {"figures/amp_bleu.png", "figures/amp_bleu_adaptive.png", "figures/amp_grasp_paper.png",
                "figures/amp_fig7_motions.png", "figures/amp_fig8_regression.png",
                *(f"figures/amp_hmm_{s}.png" for s in ev["bleu"]["table"])}
    assert expected <= set(figures)
    for ref in expected:
        assert (tmp_path / ref).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert html.count('src="data:image/png;base64,') == len(figures)


def test_closed_loop_table(evaluated_run, tmp_path):
    run = Path(shutil.copytree(evaluated_run, tmp_path / "run"))
    ev = json.loads((run / "evaluation.json").read_text())
    runs = [{"seed": 0, "success": True, "lateral_error_mm": 0.004, "depth_mm": 5.0, "yaw_error_deg": 0.1,
             "outcome": "ok", "mcap": "closed_loop/seed_00.mcap"},
            {"seed": 1, "success": False, "lateral_error_mm": None, "depth_mm": 1.0, "yaw_error_deg": 2.5,
             "outcome": "failed", "failed_instruction": "IO aemm on (line 3): closed on nothing", "mcap": ""}]
    binding = {"insert2": {"generated": [3, 7, 5, 1, 1, 11, 7, 3], "bound": [3, 7, 5, 1, 11, 7, 3],
                           "dropped": [{"position": 4, "motion": 1}],
                           "left_out": [{"position": 5, "motion": 3, "instruction": "AxisMove 5 -30"}]}}
    ev["closed_loop"] = {"part": "gear", "skills": ["insert2"], "binding": binding, "runs": runs, "success_rate": 0.5,
                         "finetuned": {"runs": runs[:1], "success_rate": 1.0}}
    (run / "evaluation.json").write_text(json.dumps(ev))
    md = to_markdown(amp_blocks(run))
    assert "**As generated:** success rate 50 % over 2 seeded runs" in md and "success rate 100 % over 1 runs" in md
    assert "| insert2 | 3 7 5 1 1 11 7 3 | 3 7 5 1 11 7 3 | 1 at 4 | 3 (`AxisMove 5 -30`) |" in md
    assert "| 0 | yes | ok | 4.0 | 0.10 | 5.00 |  | `seed_00.mcap` |" in md
    assert "| 1 | no | failed | - | 2.50 | 1.00 | IO aemm on (line 3): closed on nothing | - |" in md
    ev["closed_loop"] = {"part": "gear", "skills": ["insert2"], "runs": [], "success_rate": 0.0,
                         "binding_error": "insert2: the generated sequence 1 7 3 has no 11 (ForceControlAxis)"}
    (run / "evaluation.json").write_text(json.dumps(ev))
    assert "Not run: binding refused a generated sequence.** insert2: the generated sequence 1 7 3 has no 11" \
        in to_markdown(amp_blocks(run))
