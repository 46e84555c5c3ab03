"""Export a dataset (``workbench.record.dataset.Dataset``) as Parquet files (`workbench export`).

The layout, in the output folder::

    frames.parquet     one row per frame of every demonstration, in dataset order: run, demo,
                       frame (its number in the demonstration), then ``Dataset.frames``' columns
                       (step, sim_time, the state / command / wrench fields, each camera's image
                       reference ``.log_time`` and ``.index``), plus per camera
                       ``camera/<name>/image.path``: the image file (relative to the folder) of
                       the latest frame at or before the row's step (empty before the first)
    outcomes.parquet   ``Dataset.outcomes``: one row per demonstration (lists as JSON text)
    images/<run>/demo_NNN/<camera>/<log_time ns>.<jpg|png>
                       every camera frame once, the encoded bytes as recorded
    info.json          the source, the row and demo counts, every column of frames.parquet with
                       its type, the layout version

Images are files beside the tables rather than bytes in them: a camera runs at 10 Hz and the
frames at 100 Hz, so a bytes column would repeat each image ten times.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
from tqdm import tqdm

from workbench.record.dataset import Dataset, frame_table, scalar_columns

LAYOUT = 1  # info.json's layout version
EXTENSIONS = {"jpeg": "jpg", "png": "png"}


def _images(rec, camera: str, folder: Path, out: Path) -> dict[int, str]:
    """Write a camera's frames into ``folder``; {log_time ns: path relative to ``out``}."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for m in rec.messages(f"/camera/{camera}/image"):
        t_ns = round(m.time * 1e9)
        path = folder / f"{t_ns:012d}.{EXTENSIONS.get(m.payload['format'], m.payload['format'])}"
        path.write_bytes(m.payload["data"])
        paths[t_ns] = str(path.relative_to(out))
    return paths


def export_parquet(dataset: Dataset, out) -> Path:
    """Write ``dataset`` in the module's layout into ``out``; the path of frames.parquet."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tables = []
    for d in tqdm(dataset, desc="export", unit="demo"):
        with d.open() as rec:
            frames = frame_table(rec)
            run_dir = out / "images" / ("" if d.label == "." else d.label) / d.mcap.stem
            for camera in rec.cameras:
                paths = _images(rec, camera, run_dir / camera, out)
                times = frames[f"camera/{camera}/image.log_time"]
                frames[f"camera/{camera}/image.path"] = times.map(lambda t: paths.get(int(t), "") if pd.notna(t) else "")
        frames.insert(0, "frame", range(len(frames)))
        frames.insert(0, "demo", d.demo)
        frames.insert(0, "run", d.label)
        tables.append(frames.reset_index(drop=True))
    frames = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    table = pa.Table.from_pandas(frames, preserve_index=False)
    pq.write_table(table, out / "frames.parquet")
    pq.write_table(pa.Table.from_pandas(scalar_columns(dataset.outcomes), preserve_index=False),
                   out / "outcomes.parquet")
    info = {"layout": LAYOUT, "source": str(dataset.root), "demos": len(dataset), "frames": len(frames),
            "columns": {f.name: str(f.type) for f in table.schema}}
    (out / "info.json").write_text(json.dumps(info, indent=2))
    return out / "frames.parquet"
