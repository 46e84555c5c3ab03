"""Assembly motion primitives (seed 000, Table 1): the instruction set and its script format.

``parse(text, source=...) -> Script`` raises ``ScriptError`` (``.source``, ``.line``, ``.col``,
``.expected``); ``Script.motions`` is the motion-number sequence the learners use. ``@part`` /
``@skill`` directives label instructions; ``workbench.experiments.amp_hmm.segment`` cuts recorded demonstrations
into per-skill segments.
"""

from workbench.experiments.amp_hmm.language import MOTION_NAMES, OUTCOMES, SPECS, Instruction, Script
from workbench.experiments.amp_hmm.parser import ScriptError, parse, parse_file

__all__ = ["MOTION_NAMES", "OUTCOMES", "SPECS", "Instruction", "Script", "ScriptError", "parse", "parse_file"]
