"""Simulated assembly cell: world, axes, gripper, F/T sensor, cameras, lights, parts catalog."""

from .cell import Cell, Part

__all__ = ["Cell", "Part"]
