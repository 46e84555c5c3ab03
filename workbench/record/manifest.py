"""Run manifest: what a recording was made from (config, seed, versions, git revision)."""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import platform
import subprocess
from pathlib import Path

PACKAGES = ("workbench", "numpy", "scipy", "pybullet", "opencv-python-headless", "rerun-sdk", "mcap",
            "foxglove-schemas-protobuf", "hydra-core", "pandas", "scikit-learn", "hmmlearn")


def package_versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_revision() -> str:
    root = Path(__file__).resolve().parents[2]
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True,
                             timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return (rev or "unknown") + ("+dirty" if dirty and rev else "")


def build_manifest(config_yaml: str, seed: int, demo: int, experiment: str) -> dict[str, str]:
    """MCAP metadata values are strings: nested parts are YAML/JSON text."""
    return {
        "experiment": experiment,
        "seed": str(seed),
        "demo": str(demo),
        "config": config_yaml,
        "packages": json.dumps(package_versions(), sort_keys=True),
        "git_revision": git_revision(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "units": "SI: m, rad, s, N, N·m (the simulator runs in mm, kg, s)",
    }
