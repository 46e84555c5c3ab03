"""`workbench report`: a run's recordings as reports/<experiment>/index.md and a self-contained index.html."""

from workbench.report.build import build_report
from workbench.report.run import Run
from workbench.report.sections import Section, default_sections
from workbench.report.sweep import build_sweep_report

__all__ = ["build_report", "build_sweep_report", "Run", "Section", "default_sections"]
