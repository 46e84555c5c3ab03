"""`workbench report`: a run's recordings as reports/<experiment>/index.md and a self-contained index.html."""

from .build import build_report
from .run import Run, find_run, read_summary
from .sections import Section, default_sections

__all__ = ["build_report", "find_run", "read_summary", "Run", "Section", "default_sections"]
