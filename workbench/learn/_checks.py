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


def check_arrays(name: str, arrays, column_vectors: bool = False, same_width: bool = False) -> list[np.ndarray]:
    """A non-empty list of finite (T_n, d) float arrays; one ndarray is a list of one.
    ``column_vectors``: a (T_n,) array is a (T_n, 1) signal; ``same_width``: every d is the first's."""
    if isinstance(arrays, np.ndarray) and arrays.ndim in ((1, 2) if column_vectors else (2,)):
        arrays = [arrays]  # one demonstration
    if arrays is None or isinstance(arrays, (str, bytes)) or not hasattr(arrays, "__iter__"):
        raise ValueError(f"{name}: expected a list of (T_n, d) arrays, got {type(arrays).__name__}")
    try:
        out = [np.asarray(a, float) for a in arrays]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a list of (T_n, d) float arrays ({exc})") from exc
    if not out:
        raise ValueError(f"{name}: expected a non-empty list of (T_n, d) arrays")
    for n, a in enumerate(out):
        if column_vectors and a.ndim == 1:
            out[n] = a = a.reshape(-1, 1)
        if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
            raise ValueError(f"{name}[{n}]: expected a (T_n, d) array, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}[{n}]: contains non-finite values")
        if same_width and a.shape[1] != out[0].shape[1]:
            raise ValueError(f"{name}[{n}]: dimension {a.shape[1]} differs from {name}[0]'s {out[0].shape[1]}")
    return out
