"""Shared fixtures: composed configs and one real recorded run (2 demos) per test session."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir

from workbench.apps import CONF_DIR
from workbench.config import register

register()
ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = ROOT / ".venv" / "bin"


def make_config(*overrides: str, name: str = "config"):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(name, overrides=list(overrides))


def markdown_tables(md: str) -> list[list[list[str]]]:
    """Every Markdown table of a page as rows of cells (header first, separator left out)."""
    tables, current = [], []
    for line in md.splitlines() + [""]:
        if line.startswith("|"):
            if not line.startswith("|---"):
                current.append([c.strip() for c in line.strip("|").split(" | ")])
        elif current:
            tables.append(current)
            current = []
    return tables


@pytest.fixture(scope="session")
def config():
    return make_config


@pytest.fixture(scope="session")
def recorded_run(tmp_path_factory) -> Path:
    """A real run of the default experiment: 2 scripted demonstrations, seed 0."""
    from workbench.record.recorder import record_run

    out = tmp_path_factory.mktemp("run")
    record_run(make_config("demos=2", "seed=0"), out)
    assert json.loads((out / "run.json").read_text())["demos"]
    return out
