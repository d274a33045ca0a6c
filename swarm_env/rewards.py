"""Reward terms and swarm metrics.

Each agent's reward is ``w_error * error + w_progress * progress + w_collision * collision +
alive_bonus`` (``alive_bonus`` 0 by default):

| term | value | meaning |
| --- | --- | --- |
| ``error`` | ``-relative_error``, or ``-error_scale * log(1 + relative_error / error_scale)`` when ``error_scale > 0`` | distance to the boundary over its size (PAPER_NOTES item 8); the log form keeps paying for precision below ``error_scale`` |
| ``progress`` | ``clip(v_t / progress_speed, -1, 1) * max(0, 1 - relative_error / progress_band)`` (with ``progress_peak``, a ``v_t / progress_speed`` above 1 counts as ``2 - v_t / progress_speed``) | speed ``v_t`` along the boundary's tangent, counted only near the boundary |
| ``collision`` | ``-1`` if another agent is closer than ``min_distance``; with ``separation_distance > min_distance``, ``-separation_weight (separation_distance - d) / (separation_distance - min_distance)`` for a nearest distance ``d`` between them (``separation_weight`` 1 by default: the ramp reaches a collision's -1 at ``min_distance``); else 0 | |

``v_t`` is the step's displacement projected on the boundary tangent at the start of the step,
over ``dt``. On a 2D circle the tangent points the way the paper's law travels (clockwise on the
paper's field); a sphere has no tangent, so its progress is zero.
"""

from __future__ import annotations

import numpy as np

from swarm_env.kernels import reward_terms as _kernel_reward_terms


def reward_terms(params, displacement, tangent, relative_error, nearest_distance, alive):
    """The terms of the module table and their weighted sum, each ``(E, N)``, zero for agents not
    in ``alive``; computed in one compiled pass (:func:`swarm_env.kernels.reward_terms`), with
    the weights of ``params`` (:func:`swarm_env.kernels.step_params`). ``nearest_distance`` is
    ``(E, N, k >= 1)``, nearest first.

    Returns ``({"error": ..., "progress": ..., "collision": ...}, total)``.
    """
    error, progress, collision, total = _kernel_reward_terms(
        displacement, tangent, relative_error, nearest_distance, alive, params
    )
    return {"error": error, "progress": progress, "collision": collision}, total


def collision_flags(nearest_distance: np.ndarray, min_distance: float) -> np.ndarray:
    """``True`` where an agent's nearest neighbour is closer than ``min_distance``."""
    return nearest_distance < min_distance


def coverage(coordinate: np.ndarray, near: np.ndarray, bins: int) -> np.ndarray:
    """Fraction of ``bins`` equal arcs of the boundary that hold an agent close to it, ``(E,)``.

    ``coordinate`` in ``[0, 1)`` is the agents' place along the boundary and ``near`` marks those
    within the coverage tolerance.
    """
    e = coordinate.shape[0]
    b = np.minimum((coordinate * bins).astype(np.int64), bins - 1)
    occupied = np.zeros((e, bins), dtype=bool)
    rows = np.broadcast_to(np.arange(e)[:, None], b.shape)
    occupied[rows[near], b[near]] = True
    return occupied.mean(axis=1)


def pair_distances(positions: np.ndarray) -> np.ndarray:
    """Distances between every pair of agents, ``(E, N, N)``, from positions ``(E, N, dim)``."""
    diff = positions[:, :, None, :] - positions[:, None, :, :]
    return np.sqrt(np.einsum("eijd,eijd->eij", diff, diff))


def living_pairs(alive: np.ndarray) -> np.ndarray:
    """``(E, N, N)``: ``True`` for each pair of two different agents alive in ``alive`` ``(E, N)``."""
    n = alive.shape[1]
    return alive[:, :, None] & alive[:, None, :] & ~np.eye(n, dtype=bool)[None]


def min_pair_distance(positions: np.ndarray, alive: np.ndarray) -> np.ndarray:
    """Smallest distance between two living agents in each env, ``(E,)`` (``inf`` if < 2)."""
    d = np.where(living_pairs(alive), pair_distances(positions), np.inf)
    return d.reshape(positions.shape[0], -1).min(axis=1)


def metrics(
    positions: np.ndarray,
    alive: np.ndarray,
    relative_error: np.ndarray,
    coordinate: np.ndarray,
    nearest_distance: np.ndarray,
    min_distance: float,
) -> dict[str, np.ndarray]:
    """The swarm metrics of :meth:`swarm_env.world.World.metrics`, each ``(E,)``, from the state
    ``(E, N, ...)``: ``coordinate`` is the agents' place along the boundary in ``[0, 1)`` and
    ``nearest_distance`` the distance to each one's nearest neighbour."""
    count = alive.sum(axis=1)
    err = np.where(alive, relative_error, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(count > 0, err.sum(axis=1) / np.maximum(count, 1), np.nan)
    maxe = np.where(count > 0, np.where(alive, relative_error, -np.inf).max(axis=1), np.nan)
    near = alive & (relative_error < 0.05)
    return {
        "mean_relative_error": mean,
        "max_relative_error": maxe,
        "coverage": coverage(coordinate, near, positions.shape[1]),
        "min_pair_distance": min_pair_distance(positions, alive),
        "collisions": (collision_flags(nearest_distance, min_distance) & alive).sum(axis=1),
        "alive": count,
    }
