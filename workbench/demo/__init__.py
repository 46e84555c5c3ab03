"""Demonstrators: scripted teachers that drive a cell through a skill."""

from .scripted import PHASES, DemoFailed, PickAndInsert

__all__ = ["PHASES", "DemoFailed", "PickAndInsert"]
