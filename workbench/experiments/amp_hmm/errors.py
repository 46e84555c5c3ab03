"""How an AMP instruction fails: the executor and the image programs raise these, and the
instruction is reported with the exception's ``outcome`` (the script stops there)."""

from __future__ import annotations


class InstructionFailed(RuntimeError):
    outcome = "failed"


class InstructionTimeout(InstructionFailed):
    outcome = "timeout"
