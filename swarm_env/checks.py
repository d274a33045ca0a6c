"""The checks every part of the package shares: ints, reals, seeds, start points, and how a bad
value is named in an error."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np


def is_int(value: Any) -> bool:
    """An int or numpy int, not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_real(value: Any) -> bool:
    """A real number (int, float or numpy scalar), not a bool, a string or an array."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def got(value: Any) -> str:
    """``repr(value)``, with its type for what could pass for a number (``'5' (str)``, ``True (bool)``)."""
    return f"{value!r} ({type(value).__name__})" if isinstance(value, (str, bytes, bool)) else repr(value)


def check_seed(seed: Any, optional: bool = True) -> int | None:
    """``seed`` as an int, or ``ValueError`` unless it is a non-negative int (numpy ints too, not
    bools) or, if ``optional``, None: the one check of every seed the package takes."""
    if seed is None and optional:
        return None
    if not (is_int(seed) and seed >= 0):
        raise ValueError(f"seed must be {'None or ' if optional else ''}a non-negative int, got {got(seed)}")
    return int(seed)


def first_bad_point(points: np.ndarray, radius: float) -> tuple[tuple[int, ...], str] | None:
    """The first of ``points`` ``(..., dim)`` that is not finite or, if all are, the first farther
    than ``radius`` from the origin (an agent there is terminated on its first step): its index and
    ``"not finite"`` or ``"outside"``; None if every point is finite and inside. The check of every
    start the package takes (``start_points``, ``reset(positions=...)``, the ``start_positions``
    option); each caller names the offending point in its own terms."""
    finite = np.isfinite(points).all(axis=-1)
    if not finite.all():
        return tuple(int(i) for i in np.argwhere(~finite)[0]), "not finite"
    outside = np.sum(points * points, axis=-1) > radius * radius
    if outside.any():
        return tuple(int(i) for i in np.argwhere(outside)[0]), "outside"
    return None
