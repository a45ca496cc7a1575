"""Exceptions raised by multifric.

Every error about user input is a :class:`ParameterError` (a ``ValueError``)
whose message names the parameter, the value it was given and the rule it
broke, and is raised before any integration starts.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "MultifricError",
    "ParameterError",
    "SimulationError",
    "check_positive",
    "check_finite",
    "check_nonnegative",
    "check_rtol",
]


class MultifricError(Exception):
    """Base class of every error multifric raises on purpose."""


class ParameterError(MultifricError, ValueError):
    """A parameter or initial value breaks a stated rule.

    Parameters
    ----------
    name : str
        The parameter's name as the user wrote it (paper symbol where one exists).
    value : object
        The offending value.
    rule : str
        The rule it broke, e.g. ``"must be > 0"``.
    """

    def __init__(self, name: str, value, rule: str):
        self.name = name
        self.value = value
        self.rule = rule
        super().__init__(f"{name}={_fmt(value)}: {rule}")


class SimulationError(MultifricError):
    """Raised inside a run when the unified system cannot be solved.

    The integrator catches it and ends the run with a partial result whose
    ``status`` says why; it never reaches the user as a bare traceback.
    """

    def __init__(self, status: str, message: str):
        self.status = status
        super().__init__(message)


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, np.ndarray):
        # one line whatever the shape (the CLI prints the message as one line)
        return np.array2string(value, precision=6, separator=", ",
                               max_line_width=10**9).replace("\n", "")
    return repr(value)


def check_finite(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array, raising if any entry is NaN or infinite, or is a
    string or a bool (``float("0.3")`` and ``float(True)`` would pass: a quoted number or
    a flag given for a number is a mistake to name, not to convert)."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise ParameterError(name, value, "must be a number or an array of numbers, not "
                             f"{type(value).__name__}")
    if isinstance(value, (list, tuple, np.ndarray)) and np.asarray(value).dtype.kind in "USb":
        raise ParameterError(name, value, "must be a number or an array of numbers, not "
                             "strings or bools")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "must be a number or an array of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, "must be finite (no NaN or infinity)")
    return arr


def _scalar(name: str, value) -> float:
    """``float(check_finite(name, value))``, without the array for a plain float or int
    (the checks of every ``simulate`` call)."""
    if type(value) is float or type(value) is int:
        v = float(value)
        if not math.isfinite(v):
            raise ParameterError(name, value, "must be finite (no NaN or infinity)")
        return v
    arr = check_finite(name, value)
    if arr.ndim != 0:
        raise ParameterError(name, value, "must be a single number")
    return float(arr)


#: the range of a relative tolerance: below 100 machine epsilons scipy's solvers (and
#: DOP853c, their port) raise it to that floor, so the run would not be at the rtol it
#: reports; above 0.1 the error control no longer holds a step to any accuracy (the sphere
#: at rtol 0.3 produced NaN, its step through the slip's end unchecked)
RTOL_RANGE = (100 * np.finfo(float).eps, 0.1)


def check_rtol(name: str, value) -> float:
    """Return ``float(value)``, raising unless it is a finite relative tolerance in
    :data:`RTOL_RANGE` (2.2e-14 to 0.1)."""
    v = _scalar(name, value)
    lo, hi = RTOL_RANGE
    if not lo <= v <= hi:
        raise ParameterError(name, v, f"must be in [{lo:.2g}, {hi:g}] (below, the solvers "
                             f"floor it at {lo:.2g}; above, the error control fails)")
    return v


def check_positive(name: str, value) -> float:
    """Return ``float(value)``, raising unless it is finite and > 0."""
    v = _scalar(name, value)
    if not v > 0.0:
        raise ParameterError(name, v, "must be > 0")
    return v


def check_nonnegative(name: str, value) -> float:
    """Return ``float(value)``, raising unless it is finite and >= 0."""
    v = _scalar(name, value)
    if not v >= 0.0 or math.isnan(v):
        raise ParameterError(name, v, "must be >= 0")
    return v
