"""The seed 001 report section is only for seed 001's runs."""

from workbench.experiment import for_run
from workbench.report import build_report


def test_no_precision_section_for_other_runs(recorded_run, tmp_path):
    build_report(recorded_run, tmp_path, keyframes=0, experiment=for_run(recorded_run))
    md = (tmp_path / "index.md").read_text()
    assert "Fig. 7" not in md and "Table I" not in md
