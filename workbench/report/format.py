"""How report tables write numbers: a value, a mean ± std, a count of things and a vector, one
function each, so that every section writes them alike ("-" for a missing value)."""

from __future__ import annotations

from typing import Iterable

import numpy as np


def num(value, digits: int = 2, scale: float = 1.0, finite: bool = False) -> str:
    """``value * scale`` with ``digits`` decimals; "-" for None (and, with ``finite``, for NaN / ±inf)."""
    if value is None or (finite and not np.isfinite(value)):
        return "-"
    return f"{value * scale:.{digits}f}"


def mean_std(values: Iterable, digits: int = 2, finite: bool = False) -> str:
    """"mean ± std" of ``values`` (sample standard deviation, 0 for a single value) with ``digits``
    decimals, leaving out None (and, with ``finite``, NaN / ±inf); "-" when nothing is left."""
    values = [v for v in values if v is not None and (not finite or np.isfinite(v))]
    if not values:
        return "-"
    return f"{np.mean(values):.{digits}f} ± {np.std(values, ddof=1) if len(values) > 1 else 0.0:.{digits}f}"


def mean_std_cell(cell: dict | None, digits: int = 2) -> str:
    """A summary ``{"mean": ..., "std": ...}`` as "mean ± std" (no std: 0); "-" without a finite mean."""
    if not cell or cell.get("mean") is None or not np.isfinite(cell["mean"]):
        return "-"
    return f"{cell['mean']:.{digits}f} ± {cell.get('std', 0.0):.{digits}f}"


def plural(count: int, word: str) -> str:
    """'1 demonstration', '3 demonstrations'."""
    return f"{count} {word}{'' if count == 1 else 's'}"


def vector(values, digits: int = 1) -> str:
    """'[1.0, -2.5]' ("-" for None or an empty vector)."""
    values = [] if values is None else list(np.ravel(values))
    return "[" + ", ".join(f"{v:.{digits}f}" for v in values) + "]" if values else "-"
