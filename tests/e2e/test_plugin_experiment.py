"""A new experiment is one package plus one YAML file: a throw-away experiment written into a temp
folder (a teacher, one topic, one report section, its preset), registered by entry points as an
installed package would be, then recorded and reported by the real `workbench` commands. No file
of the workbench is touched."""

from __future__ import annotations

import json
import os
import subprocess
import textwrap
from pathlib import Path

import pytest

from workbench.record.reader import Recording

pytestmark = pytest.mark.slow
VENV_BIN = Path(__file__).resolve().parents[2] / ".venv" / "bin"

PACKAGE = {
    "__init__.py": '"""A throw-away experiment: the gantry jogs its x axis in steps."""\n',
    "experiment.py": '''
        from dataclasses import dataclass

        from workbench.experiment import Experiment, Protocol
        from workbench.report.document import Heading, Table

        from toy_exp.topics import TOPICS


        @dataclass
        class ToyDemoConfig:
            jogs: int = 3  # x jogs per demonstration
            jog_mm: float = 10.0


        class Jogger:
            def __init__(self, cell, cfg, rng):
                self.m, self.cfg, self.rng = cell.manipulators["gantry"], cfg.demo, rng

            def run(self, tick, phase, emit):
                phase("jog")
                for i in range(self.cfg.jogs):
                    self.m.move(x=self.m.servo("x").target + self.cfg.jog_mm * self.rng.choice([-1.0, 1.0]))
                    while not self.m.idle:
                        tick()
                    emit("/toy/jog", {"index": i, "x_mm": float(self.m.servo("x").target)})
                return {"outcome": "success", "jogs": self.cfg.jogs}


        def jog_section(run):
            rows = []
            for demo in run.demos:
                table = demo.recording.table("/toy/jog")
                rows.append([demo.stem, str(len(table)), f"{table['x_mm'].iloc[-1]:.1f}"])
            yield Heading("Toy jogs")
            yield Table(["demo", "jogs", "last x [mm]"], rows)


        class Toy(Experiment):
            name = "toy"
            demo = "toy"
            summary = "a throw-away test experiment"
            config = {"demo": (ToyDemoConfig,)}

            def topics(self):
                return TOPICS

            def teacher(self, cfg, demo):
                return cfg.cell, lambda cell, rng, stem: Jogger(cell, cfg, rng)

            def report_sections(self):
                return (jog_section,)

            def protocols(self):
                return (Protocol("toy", stages=("record", "report"), quick={"record": ("demos=1",)}),)
    ''',
    "topics.py": '''
        from workbench.record.topics import JsonKind, TopicSpec

        JOG = {"type": "object", "required": ["index", "x_mm"],  # complete: Foxglove's JSON Schema subset
               "properties": {"index": {"type": "integer", "description": "the jog's number"},
                              "x_mm": {"type": "number", "description": "the x target after it, mm"}}}
        TOPICS = (TopicSpec("/toy/jog", JsonKind("toy.Jog", JOG), "after every jog", "mm", "the toy's x jogs"),)
    ''',
    "conf/toy.yaml": '''
        # the toy experiment's preset: `workbench record experiment=toy`
        name: toy
        demos: 2
        demo:
          name: toy
          jogs: 4
        record:
          rerun: false
    ''',
}
ENTRY_POINTS = """
[workbench.experiments]
toy = toy_exp.experiment:Toy

[workbench.topics]
toy = toy_exp.topics:TOPICS
"""


def install_toy(site: Path) -> None:
    for name, text in PACKAGE.items():
        path = site / "toy_exp" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip())
    info = site / "toy_exp-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-exp\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(ENTRY_POINTS)


def workbench(*args: str, cwd: Path, env: dict) -> str:
    proc = subprocess.run([str(VENV_BIN / "workbench"), *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, f"workbench {' '.join(args)}: {proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout


def test_a_new_experiment_records_and_reports_without_touching_the_workbench(tmp_path):
    site = tmp_path / "site"
    install_toy(site)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")]))}
    work = tmp_path / "work"
    work.mkdir()

    listed = workbench("experiments", cwd=work, env=env)
    assert "toy" in listed and "a throw-away test experiment" in listed
    assert "/toy/jog" in workbench("topics", cwd=work, env=env)

    workbench("record", "experiment=toy", "seed=3", cwd=work, env=env)
    (run_dir,) = (work / "recordings" / "toy").iterdir()
    run = json.loads((run_dir / "run.json").read_text())
    assert [d["outcome"] for d in run["demos"]] == ["success", "success"]
    assert run["demos"][0]["jogs"] == 4  # the preset's demo key reached the teacher
    with Recording.open(run_dir / "demo_000.mcap") as rec:
        assert rec.topics["/toy/jog"].schema == "toy.Jog"
        jogs = rec.table("/toy/jog")
    assert list(jogs["index"]) == [0, 1, 2, 3]
    assert set(abs(jogs["x_mm"].diff().dropna().round(6))) == {10.0}

    workbench("report", "experiment=toy", cwd=work, env=env)
    md = (work / "reports" / "toy" / run_dir.name / "index.md").read_text()  # a folder per run
    assert "## Toy jogs" in md and "| demo_001 | 4 |" in md

    # `workbench reproduce` runs its protocol: record and report, at the quick size (one demo)
    out = workbench("reproduce", "size=quick", "presets=[toy]", cwd=work, env=env)
    (quick,) = (work / "recordings" / "toy").glob("reproduce_quick_*")
    assert len(json.loads((quick / "run.json").read_text())["demos"]) == 1
    assert (quick / "record.log").is_file() and (quick / "report.log").is_file()
    assert "| toy | record |" in out and "| toy | report |" in out and "ok" in out, out
    assert str(Path("reports") / "toy" / quick.name / "index.html") in out
