"""Simulated assembly cell: world, axes, gripper, F/T sensor, cameras, lights, parts catalog."""

from workbench.cell.cell import Cell, Part

__all__ = ["Cell", "Part"]
