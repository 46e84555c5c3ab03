"""build_report: index.md with figure files and a self-contained index.html."""

from __future__ import annotations

import json
import re

from workbench.record.reader import Recording
from workbench.report import build_report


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
