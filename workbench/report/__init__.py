"""`workbench report`: a run's recordings as reports/<experiment>/index.md and a self-contained index.html."""

from .build import build_report
from .run import Run, find_run, is_sweep, read_summary
from .sections import Section, default_sections
from .sweep import build_sweep_report

__all__ = ["build_report", "build_sweep_report", "find_run", "is_sweep", "read_summary", "Run", "Section",
           "default_sections"]
