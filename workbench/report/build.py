"""Assemble a report from its sections and write it."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from . import document
from .insertion import insertion_csv
from .run import Run
from .sections import Section, default_sections


def build_report(run_dir: Path, out_dir: Path, keyframes: int = 6,
                 sections: Sequence[Section] | None = None) -> Path:
    """Write ``out_dir``/index.md (+ figures/) and a self-contained index.html; returns index.html."""
    sections = default_sections(keyframes) if sections is None else sections
    with Run(run_dir) as run:
        blocks = [block for section in sections for block in section(run)]
    out_dir = Path(out_dir)
    page, _ = document.write(blocks, out_dir)
    insertion_csv([run_dir], out_dir)  # insertion.csv of an insertion study run, else nothing
    return page
