"""`workbench record --multirun` through Hydra's launcher plugins: a 2-job sweep (seed=0,1, one demo
each) with submitit's local executor and with joblib; every job must leave a readable recording in
its sweep directory, ${recordings_dir}/${name}/multirun_<time>/<job num>."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from workbench.parallel import cores
from workbench.record.reader import Recording

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
WORKBENCH = next((p for p in (ROOT / ".venv" / "bin" / "workbench", Path(sys.executable).parent / "workbench")
                  if p.exists()), None)
SEEDS = (0, 1)
TIMEOUT_S = 120  # a sweep takes ~15 s; a hung job must fail the test, not hang the session


def _readable(text: str, limit: int = 4000) -> str:
    text = re.sub(r"[^\n]*\r", "", text)  # drop tqdm's carriage-return redraws
    return text[-limit:]


def _submitit_logs(sweep: Path) -> str:
    logs = sorted(sweep.glob(".submitit/*/*_log.err")) + sorted(sweep.glob(".submitit/*/*_log.out"))
    return "\n".join(f"--- {p.relative_to(sweep)}\n{_readable(p.read_text(errors='replace'), 1500)}" for p in logs)


def run_sweep(tmp_path: Path, launcher: str, *extra: str) -> Path:
    """Run the sweep in a subprocess (its own process group); returns its sweep directory."""
    if WORKBENCH is None:
        pytest.skip("the `workbench` console script is not installed next to this python")
    out_dir = tmp_path / "recordings"
    cmd = [str(WORKBENCH), "record", "--multirun", f"seed={','.join(map(str, SEEDS))}", "demos=1",
           f"recordings_dir={out_dir}", f"hydra/launcher={launcher}", *extra]
    env = dict(os.environ, HYDRA_FULL_ERROR="1")
    proc = subprocess.Popen(cmd, cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and every worker it started
        stdout, stderr = proc.communicate()
        pytest.fail(f"`{' '.join(cmd)}` did not finish within {TIMEOUT_S} s\n"
                    f"stdout:\n{_readable(stdout)}\nstderr:\n{_readable(stderr)}")
    sweeps = sorted((out_dir / "pick_insert").glob("multirun_*"))
    logs = _submitit_logs(sweeps[0]) if sweeps else ""
    assert proc.returncode == 0, (f"`{' '.join(cmd)}` exited {proc.returncode}\nstdout:\n{_readable(stdout)}\n"
                                  f"stderr:\n{_readable(stderr)}\n{logs}")
    assert len(sweeps) == 1, f"expected one sweep dir under {out_dir / 'pick_insert'}, got {sweeps}"
    return sweeps[0]


def check_jobs(sweep: Path, processes: int) -> None:
    """Every job's recording is readable, and its ``jobs=0`` meant ``processes`` (its recorded config)."""
    assert (sweep / "multirun.yaml").exists()
    jobs = sorted((p for p in sweep.iterdir() if p.is_dir() and p.name.isdigit()), key=lambda p: int(p.name))
    assert [p.name for p in jobs] == [str(i) for i in range(len(SEEDS))], sorted(p.name for p in sweep.iterdir())
    for job, seed in zip(jobs, SEEDS):
        overrides = yaml.safe_load((job / ".hydra" / "overrides.yaml").read_text())
        assert f"seed={seed}" in overrides, (job, overrides)
        run = json.loads((job / "run.json").read_text())
        assert run["seed"] == seed and len(run["demos"]) == 1, (job, run)
        assert not run.get("interrupted"), (job, run)
        assert run["demos"][0]["outcome"] in ("success", "failed"), (job, run)
        mcap = job / "demo_000.mcap"
        assert mcap.exists() and (job / "demo_000.rrd").exists(), sorted(p.name for p in job.iterdir())
        with Recording.open(mcap) as rec:
            topics = rec.topics
            assert topics["/tf"].count > 0, (job, topics["/tf"])
            images = [t for t in topics if t.startswith("/camera/") and t.endswith("/image")]
            assert images and all(topics[t].count > 0 for t in images), (job, images)
            assert rec.manifest["seed"] == str(seed), (job, rec.manifest.get("seed"))
            assert yaml.safe_load(rec.manifest["config"])["jobs"] == processes, job  # its share of the cores


def test_sweep_with_submitit_local(tmp_path):
    sweep = run_sweep(tmp_path, "submitit_local")
    check_jobs(sweep, 1)  # submitit starts every job at once
    # submitit kept one job folder per sweep point
    assert len([p for p in (sweep / ".submitit").iterdir() if p.name.isdigit()]) == len(SEEDS)


def test_sweep_with_joblib(tmp_path):
    sweep = run_sweep(tmp_path, "joblib", f"hydra.launcher.n_jobs={len(SEEDS)}")
    check_jobs(sweep, max(1, cores() // len(SEEDS)))  # n_jobs jobs at once share the cores
    # the sweep's report: a page aggregating the jobs (mean ± std over seeds), one report per job
    reports = tmp_path / "reports"
    out = subprocess.run([str(WORKBENCH), "report", f"run={sweep}", f"reports_dir={reports}"], capture_output=True,
                         text=True, timeout=TIMEOUT_S)
    assert out.returncode == 0, _readable(out.stderr)
    page = reports / "pick_insert" / sweep.name
    md = (page / "index.md").read_text()
    assert "Aggregate over seeds" in md and "| (all jobs) | 2 |" in md and "| `seed=1` |" in md, md
    assert all((page / str(i) / "index.html").exists() for i in range(len(SEEDS)))
    html = (page / "index.html").read_text()
    assert '<a href="0/index.html">0</a>' in html
