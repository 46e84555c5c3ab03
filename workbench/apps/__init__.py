"""Hydra entry points, one per `workbench` verb."""

from pathlib import Path

CONF_DIR = str(Path(__file__).resolve().parents[2] / "conf")
