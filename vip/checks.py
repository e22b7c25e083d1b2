"""Checks of one hyperparameter value; each error names the argument and the value."""

from __future__ import annotations

import numpy as np


def check_positive_int(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_positive(name: str, value, allow_zero: bool = False, allow_inf: bool = False) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    ok = (value >= 0 if allow_zero else value > 0) and (allow_inf or np.isfinite(value))
    if np.isnan(value) or not ok:
        kind = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be a {kind} number, got {value!r}")
    return value


def check_positive_vector(name: str, value, size: int, allow_inf: bool = False) -> np.ndarray:
    """A positive scalar (broadcast to ``size``) or ``size`` positive numbers."""
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or {size} numbers, got {value!r}") from None
    if arr.size == 1:
        arr = np.full(size, arr[0])
    ok = arr.shape == (size,) and np.all(arr > 0) and (allow_inf or np.all(np.isfinite(arr)))
    if not ok or np.isnan(arr).any():
        raise ValueError(
            f"{name} must be a positive number or {size} positive numbers, got {value!r}"
        )
    return arr


def check_bool(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_choice(name: str, value, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}, got {value!r}")
    return value
