"""assembly-workbench: learn robotic assembly skills from recorded demonstrations."""

__version__ = "0.1.0"
