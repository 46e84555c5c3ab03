"""A Foxglove layout for a recording: the cell in 3D (/scene on /tf, from `world`), one image panel
per camera (with its calibration), the force and torque of every F/T sensor, the phases and the
events, and the log. ``layout(topics)`` builds it from a recording's topic names; the shipped ones
(``conf/foxglove/<cell>.json``, README "Recordings") are made by

    python -m workbench.record.foxglove RECORDING.mcap > conf/foxglove/<cell>.json

and imported in Foxglove with Layouts > Import from file. ``layout_topics`` lists the topics a
layout reads (a test checks that a recording has each of them).
"""

from __future__ import annotations

import json
import sys
from typing import Iterable

from workbench.record.topics import WORLD

# the 3D view's start: 0.6 m from the table's centre, 60° from the vertical
CAMERA_STATE = {"distance": 0.6, "perspective": True, "phi": 60.0, "thetaOffset": 45.0, "target": [0, 0, 0],
                "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1], "fovy": 45.0, "near": 0.001,
                "far": 100.0}


def _plot(topic: str, fields: Iterable[str], title: str) -> dict:
    return {"title": title, "paths": [{"value": f"{topic}.{k}", "enabled": True, "timestampMethod": "receiveTime",
                                       "label": k} for k in fields],
            "showLegend": True, "legendDisplay": "floating", "showXAxisLabels": True, "showYAxisLabels": True,
            "isSynced": True, "xAxisVal": "timestamp"}


def _split(ids: list, direction: str):
    """A Foxglove mosaic of ``ids`` side by side (row) or stacked (column), in equal parts."""
    if len(ids) == 1:
        return ids[0]
    half = len(ids) // 2
    return {"first": _split(ids[:half], direction), "second": _split(ids[half:], direction),
            "direction": direction, "splitPercentage": round(100 * half / len(ids), 1)}


def layout(topics: Iterable[str]) -> dict:
    """The layout of a recording with these topics (as exported by Foxglove: configById + mosaic)."""
    topics = list(topics)
    cameras = [t.split("/")[2] for t in topics if t.startswith("/camera/") and t.endswith("/image")]
    sensors = [t.split("/")[2] for t in topics if t.startswith("/wrench/") and t.count("/") == 2]
    configs: dict[str, dict] = {
        "3D!scene": {"followTf": WORLD, "followMode": "follow-none", "cameraState": CAMERA_STATE,
                     "scene": {"transforms": {"showLabel": False, "axisScale": 0.3}},
                     "topics": {"/scene": {"visible": True},
                                **{f"/camera/{c}/calibration": {"visible": True} for c in cameras}},
                     "transforms": {}, "layers": {}, "publish": {"type": "point"}, "imageMode": {}},
    }
    for c in cameras:
        configs[f"Image!{c}"] = {"title": c, "imageMode": {"imageTopic": f"/camera/{c}/image",
                                                           "calibrationTopic": f"/camera/{c}/calibration"}}
    for s in sensors:
        topic = f"/wrench/{s}/filtered" if f"/wrench/{s}/filtered" in topics else f"/wrench/{s}"
        configs[f"Plot!{s}_force"] = _plot(topic, ("fx", "fy", "fz"), f"{s} force (N, frame on /tf)")
        configs[f"Plot!{s}_torque"] = _plot(topic, ("tx", "ty", "tz"), f"{s} torque (N·m)")
    configs["StateTransitions!phases"] = {"paths": [{"value": "/events.phase", "timestampMethod": "receiveTime",
                                                     "label": "phase"}], "isSynced": True}
    configs["RawMessages!events"] = {"topicPath": "/events", "diffEnabled": False, "diffMethod": "custom",
                                     "diffTopicPath": "", "showFullMessageForDiff": False}
    configs["Log!log"] = {"searchTerms": [], "minLogLevel": 1, "topicToRender": "/log"}
    images = [k for k in configs if k.startswith("Image!")]
    plots = [k for k in configs if k.startswith("Plot!")]
    left = _split(["3D!scene", "StateTransitions!phases", "RawMessages!events", "Log!log"], "column")
    right = [x for x in (_split(images, "row") if images else None, _split(plots, "column") if plots else None) if x]
    mosaic = {"first": left, "second": _split(right, "column"), "direction": "row", "splitPercentage": 50} \
        if right else left
    return {"configById": configs, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1},
            "layout": mosaic}


def layout_topics(doc: dict) -> set[str]:
    """Every topic a layout's panels read."""
    out: set[str] = set()
    for config in doc["configById"].values():
        out.update(config.get("topics", {}))
        mode = config.get("imageMode", {})
        out.update(mode[k] for k in ("imageTopic", "calibrationTopic") if mode.get(k))
        out.update(p["value"].split(".", 1)[0] for p in config.get("paths", []))
        out.update(config[k] for k in ("topicPath", "topicToRender") if config.get(k))
    return out


def main(argv: list[str]) -> None:
    from workbench.record.reader import Recording  # deferred: the layout itself needs no reader

    if len(argv) != 1:
        raise SystemExit("usage: python -m workbench.record.foxglove RECORDING.mcap > layout.json")
    with Recording.open(argv[0]) as rec:
        print(json.dumps(layout(rec.topics), indent=2))


if __name__ == "__main__":
    main(sys.argv[1:])
