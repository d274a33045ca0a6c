"""argparse types shared by every command line of the project (``swarm-env`` and its subcommands,
the benchmarks' scripts): a bad value exits like argparse (code 2, the flag named) before any work.

| type | accepts |
| --- | --- |
| :func:`positive_int` | an int >= 1 (a count) |
| :func:`non_negative_int` | an int >= 0 (a seed, or a count where 0 means "the default") |
| :func:`positive_float` | a finite float > 0 |
| :func:`existing_dir` | the path of an existing directory |
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def positive_int(text: str) -> int:
    """argparse type: an int >= 1 (a count)."""
    value = _int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive int (>= 1), got {text!r}")
    return value


def non_negative_int(text: str) -> int:
    """argparse type: an int >= 0 (a seed, or a count where 0 means "the default")."""
    value = _int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative int (>= 0), got {text!r}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite float > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def at_least_one(text: str) -> float:
    """A finite number of at least 1 (an exponent such as ``--action-power``)."""
    value = positive_float(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of at least 1, got {text!r}")
    return value


def existing_dir(text: str) -> str:
    """argparse type: the path of an existing directory (returned as given)."""
    if not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"expected an existing directory, got {text!r} ({_missing(Path(text))})")
    return text


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an int, got {text!r}") from None


def _missing(path: Path) -> str:
    return "not a directory" if path.exists() else "no such directory"
