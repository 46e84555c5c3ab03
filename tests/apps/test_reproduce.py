"""`workbench reproduce`: the protocols' commands, and a failed stage that skips the rest of its
chain (real `workbench` commands; a config error fails in a second or two)."""

from __future__ import annotations

import signal
import subprocess
import threading
from pathlib import Path

import pytest

from tests.waiting import exited, wait_until
from workbench.apps.reproduce import Chain, launcher, plan, run_chain, select, table
from workbench.errors import ConfigError
from workbench.experiment import Protocol
from workbench.jobserver import JobServer


def test_commands_at_each_size():
    protocol = Protocol("amp_hmm", quick={"record": ("demos=3",), "evaluate": ("evaluate.closed_loop_seeds=1",)})
    run, reports = Path("rec/amp_hmm/x"), Path("reports")
    quick = dict(protocol.commands("quick", run, reports))
    assert quick == {
        "record": ["record", "experiment=amp_hmm", f"hydra.run.dir={run}", "demos=3"],
        "learn": ["learn", f"run={run}"],
        "evaluate": ["evaluate", f"run={run}", "evaluate.closed_loop_seeds=1"],
        "report": ["report", f"run={run}", f"reports_dir={reports}"],
    }
    assert dict(protocol.commands("full", run, reports))["record"] == ["record", "experiment=amp_hmm",
                                                                       f"hydra.run.dir={run}"]


def test_a_protocol_names_only_its_own_stages():
    with pytest.raises(ConfigError, match="toy.evaluate"):
        Protocol("toy", stages=("record", "report"), quick={"evaluate": ("evaluate.executions=1",)})


def test_every_preset_has_a_protocol_and_unknown_ones_are_refused():
    presets = [p.preset for p in select([])]
    assert set(presets) == {"pick_insert", "amp_hmm", "precision_align", "precision_coil", "insertion_stiffness"}
    with pytest.raises(ConfigError, match="presets: no protocol for nowhere"):
        select(["nowhere"])


def test_a_failed_stage_skips_the_rest_of_its_chain(tmp_path):
    (chain,) = plan([Protocol("pick_insert", stages=("record", "report"), quick={"record": ("demos=-1",)})],
                    "quick", tmp_path / "rec", tmp_path / "reports", "now")
    assert isinstance(chain, Chain) and chain.run_dir == tmp_path / "rec" / "pick_insert" / "reproduce_quick_now"
    with JobServer() as server:
        run_chain(chain, launcher(), threading.Lock(), server)
    record, report = chain.stages
    assert record.status.startswith("failed") and report.status == "skipped"
    assert "demos" in record.log.read_text()  # the record's own error, in its log
    assert "| pick_insert | report | 0.0 | skipped |" in table([chain], 1.0)


def test_two_runs_started_in_the_same_second_get_folders_of_their_own(tmp_path):
    first, second = (plan([Protocol("amp_hmm")], "quick", tmp_path / "rec", tmp_path / "reports", "now")[0]
                     for _ in range(2))
    assert first.run_dir.name == "reproduce_quick_now" and second.run_dir.name == "reproduce_quick_now-1"
    assert first.run_dir.is_dir() and second.run_dir.is_dir()


def test_record_and_evaluate_stages_get_their_share_of_the_cores(tmp_path):
    (chain,) = plan([Protocol("amp_hmm")], "quick", tmp_path / "rec", tmp_path / "reports", "now", stage_jobs=1)
    jobs = {s.stage: [a for a in s.args if a.startswith("jobs=")] for s in chain.stages}
    assert jobs == {"record": ["jobs=1"], "learn": [], "evaluate": ["jobs=1"], "report": []}
    (chain,) = plan([Protocol("amp_hmm")], "quick", tmp_path / "rec", tmp_path / "reports", "now")
    assert not any(a.startswith("jobs=") for s in chain.stages for a in s.args)  # 0: none passed


@pytest.mark.slow  # a real record stage, stopped
def test_a_sigterm_stops_the_running_stages_and_starts_no_more(tmp_path):
    import psutil

    from tests.conftest import VENV_BIN
    from workbench.record.reader import Recording

    proc = subprocess.Popen([str(VENV_BIN / "workbench"), "reproduce", "presets=[pick_insert]", "size=quick",
                             f"recordings_dir={tmp_path / 'rec'}", f"reports_dir={tmp_path / 'reports'}"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: list(tmp_path.glob("rec/pick_insert/*/demo_000.mcap")), 300,  # the record stage records
               "the record stage's first file", failing=lambda: exited(proc))
    stages = psutil.Process(proc.pid).children(recursive=True)
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 128 + signal.SIGTERM, err[-2000:]
    assert "stopped by signal 15" in err and "| pick_insert | report | 0.0 | skipped |" in out
    _, alive = psutil.wait_procs(stages, timeout=60)
    assert not alive  # every stage process and its workers ended
    for mcap in tmp_path.glob("rec/pick_insert/*/demo_*.mcap"):
        with Recording.open(mcap) as rec:  # finalized: its summary is there
            assert rec.topics
