"""The one check of a periodic grid's shape, shared by the grid topology and the grid start."""

from __future__ import annotations

from typing import Any

from swarm_env.checks import got, is_int


def check_grid_shape(shape: Any, n_agents: int | None = None, what: str = "") -> None:
    """``shape`` is None or ``(ns, nr)`` positive ints; with ``n_agents``, ``ns * nr`` must equal it
    (``what`` names the part that needs the grid)."""
    if shape is not None and not (
        isinstance(shape, (tuple, list)) and len(shape) == 2 and all(is_int(s) and s >= 1 for s in shape)
    ):
        raise ValueError(f"grid_shape must be None or a pair (ns, nr) of positive ints, got {got(shape)}")
    if n_agents is not None and (shape is None or shape[0] * shape[1] != n_agents):
        raise ValueError(f"{what} needs grid_shape=(ns, nr) with ns * nr == n_agents ({n_agents}), got {shape}")
