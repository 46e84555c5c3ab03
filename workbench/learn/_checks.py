"""Hyper-parameter checks shared by the learners' ``fit`` (each error names the parameter)."""

from __future__ import annotations

import numbers

import numpy as np


def check_int(name: str, value, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (integral floats such as 3.0 are accepted, bools not)."""
    ok = (isinstance(value, numbers.Integral) and not isinstance(value, bool)) or (
        isinstance(value, numbers.Real) and not isinstance(value, bool) and float(value).is_integer())
    if not ok or value < minimum:
        what = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return int(value)


def check_float(name: str, value, minimum: float = 0.0, strict: bool = False) -> float:
    """``value`` as a finite float >= ``minimum`` (> ``minimum`` if ``strict``)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and np.isfinite(value) and (
        value > minimum if strict else value >= minimum)
    if not ok:
        if minimum == 0.0:
            what = "a positive float" if strict else "a non-negative float"
        else:
            what = f"a finite float {'>' if strict else '>='} {minimum}"
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return float(value)


def check_choice(name: str, value, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name}: expected one of {tuple(choices)}, got {value!r}")
    return value


def check_random_state(name: str, value):
    """None, an int >= 0 or a numpy RandomState (what scikit-learn's estimators accept)."""
    if value is None or isinstance(value, np.random.RandomState):
        return value
    return check_int(name, value, minimum=0)
