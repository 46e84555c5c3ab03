"""Assemble a report from its sections and write it."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from workbench.report import document
from workbench.report.run import Run
from workbench.report.sections import Section, default_sections


def build_report(run_dir: Path, out_dir: Path, keyframes: int = 6, experiment=None,
                 sections: Sequence[Section] | None = None) -> Path:
    """Write ``out_dir``/index.md (+ figures/) and a self-contained index.html; returns index.html.

    ``experiment`` (a ``workbench.experiment.Experiment``) adds its sections and files; ``sections``
    replaces every section."""
    if sections is None:
        sections = default_sections(keyframes, experiment.report_sections() if experiment else ())
    with Run(run_dir) as run:
        blocks = [block for section in sections for block in section(run)]
    out_dir = Path(out_dir)
    page, _ = document.write(blocks, out_dir)
    if experiment is not None:
        experiment.report_files([Path(run_dir)], out_dir)
    return page
