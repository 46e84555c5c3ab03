"""`workbench report`: index.md with figure files, self-contained index.html, the Hydra app."""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from workbench.errors import RecordingError
from workbench.record.reader import Recording
from workbench.report import Run, build_report, find_run

WORKBENCH = Path(__file__).resolve().parents[1] / ".venv" / "bin" / "workbench"


def test_report_is_self_contained(recorded_run, tmp_path):
    page = build_report(recorded_run, tmp_path, keyframes=4)
    html, md = page.read_text(), (tmp_path / "index.md").read_text()
    demos = json.loads((recorded_run / "run.json").read_text())["demos"]
    with Recording.open(recorded_run / "demo_000.mcap") as rec:
        topics, sensors, cameras = list(rec.topics), rec.sensors, rec.cameras
    assert sensors and cameras

    # one wrench plot per sensor and one keyframe grid per camera, for every demo, all embedded
    assert html.count('src="data:image/png;base64,') == len(demos) * (len(sensors) + len(cameras))
    assert 'src="figures/' not in html and "figures/" not in html
    for topic in topics:
        assert topic in html and topic in md
    assert "pick_insert" in html and str(recorded_run.resolve()) in html

    refs = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    assert len(refs) == len(demos) * (len(sensors) + len(cameras))
    for ref in refs:
        assert (tmp_path / ref).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_phases_tile_the_demo(recorded_run):
    with Run(recorded_run) as run:
        phases, events = run.demos[0].phases, run.demos[0].events
    assert "insert" in [name for name, _, _ in phases]
    assert all(a[2] == b[1] for a, b in zip(phases, phases[1:]))  # contiguous spans
    assert phases[-1][2] == next(e["time"] for e in events if e["event"] == "demo_end")


def test_report_app(recorded_run, tmp_path):
    if not WORKBENCH.exists():
        pytest.skip(f"{WORKBENCH} missing: run `.venv/bin/pip install -e .`")
    out = subprocess.run([str(WORKBENCH), "report", f"run={recorded_run / 'demo_000.mcap'}",
                          f"out_dir={tmp_path}", "keyframes=2"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "pick_insert" / "index.html").is_file() and (tmp_path / "pick_insert" / "index.md").is_file()
    assert str(tmp_path / "pick_insert" / "index.html") in out.stdout


def test_find_run(tmp_path):
    base = tmp_path / "pick_insert"
    for i, name in enumerate(("2026-01-01_00-00-00", "multirun_x/0", "2026-01-02_00-00-00")):
        (base / name).mkdir(parents=True)
        (base / name / "run.json").write_text("{}")
        os.utime(base / name / "run.json", (1_000 + i, 1_000 + i))
    assert find_run("", str(tmp_path), "pick_insert") == base / "2026-01-02_00-00-00"
    assert find_run(str(base / "multirun_x/0/demo_000.mcap"), "", "") == base / "multirun_x/0"
    with pytest.raises(RecordingError, match="other"):
        find_run("", str(tmp_path), "other")
    with pytest.raises(RecordingError, match="no run.json"):
        find_run(str(tmp_path), "", "")
    # the newest run is a sweep's job: the sweep is reported; an experiment folder is no sweep
    (base / "multirun_x" / "multirun.yaml").write_text("{}")
    os.utime(base / "multirun_x/0/run.json", (2_000, 2_000))
    assert find_run("", str(tmp_path), "pick_insert") == base / "multirun_x"
    assert find_run(str(base / "multirun_x"), "", "") == base / "multirun_x"
    with pytest.raises(RecordingError, match="nor a sweep"):
        find_run(str(base), "", "")
