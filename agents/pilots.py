"""Pilot runs: a shipped recipe with one change, as the scripts of ``docs/generalist/compare/`` make them.

Each ``docs/generalist/compare/NAME/NAME.py`` is one :func:`run_pilot` call, run from a clone as
``python docs/generalist/compare/NAME/NAME.py SEED [STEPS [OUT]]``; its docstring says what the
change asks. The call is :func:`pilot_call`: the recipe of :mod:`agents.recipes` with the change
written over it.
"""

from __future__ import annotations

from typing import Any

from agents.recipes import recipe
from agents.train import train


def pilot_call(name: str, base: str, argv: list[str], **changes: Any) -> tuple[dict[str, Any], int, str]:
    """The :func:`agents.train.train` call of a pilot script, run as ``python NAME.py SEED [STEPS
    [OUT]]`` (``docs/generalist/compare/NAME/``): recipe ``base`` with ``changes`` written over its
    keyword arguments, ``STEPS`` in place of its ``total_steps`` when given, and ``OUT`` (default
    ``runs/NAME/seed_SEED``). Returns ``(kwargs, seed, out)``; ``SystemExit`` with the usage for
    another count of arguments."""
    if not 1 <= len(argv) <= 3:
        raise SystemExit(f"usage: python {name}.py SEED [STEPS [OUT]] (got {len(argv)} arguments)")
    seed = int(argv[0])
    kwargs = recipe(base) | changes
    if len(argv) > 1:
        kwargs["total_steps"] = int(argv[1])
    return kwargs, seed, argv[2] if len(argv) > 2 else f"runs/{name}/seed_{seed}"


def run_pilot(name: str, base: str, argv: list[str], **changes: Any) -> dict[str, float]:
    """Train the pilot of :func:`pilot_call` on one thread, without a progress bar; its final
    evaluation."""
    kwargs, seed, out = pilot_call(name, base, argv, **changes)
    return train(**kwargs, seed=seed, out=out, threads=1, progress_bar=False)
