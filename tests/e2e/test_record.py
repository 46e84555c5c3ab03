"""`workbench record` as a user runs it (`demos=1`, the command line's recording shared by the session):
what it prints, and the same payloads as the same seed recorded in this process."""

import pytest

from tests.conftest import make_config
from tests.helpers import payload_hashes as _payload_hash
from tests.helpers import run_demos as _demos
from workbench.experiment import record as record_run

pytestmark = pytest.mark.slow


def test_record_prints_where_the_files_are(cli_recorded_run):
    run_dir, stdout = cli_recorded_run  # the command exited 0
    assert f"rerun {run_dir}/demo_000.rrd" in stdout and "demo_000.mcap" in stdout
    assert (run_dir / ".hydra" / "config.yaml").exists()


def test_same_seed_same_payloads_other_seed_differs(recorded_run, cli_recorded_run, tmp_path):
    again, _ = cli_recorded_run  # seed 0 recorded again, by the command line
    assert _payload_hash(again / "demo_000.mcap") == _payload_hash(_demos(recorded_run)[0])
    other = tmp_path / "other"
    record_run(make_config("demos=1", "seed=1"), other)
    assert _payload_hash(other / "demo_000.mcap") != _payload_hash(_demos(recorded_run)[0])
