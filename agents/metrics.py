"""The figures of an evaluation: :func:`rollout` runs a policy on seeded episodes and
:func:`summarise` turns them into the table's columns (see :mod:`agents.evaluate`, whose
harness and every backend's held-out evaluation use them).

Imports nothing else of :mod:`agents`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from swarm_env.config import WorldConfig
from swarm_env.episodes import run_episodes
from swarm_env.world import StepResult, World

REACH_TOLERANCE = 0.05
#: ``collisions_after_5`` counts from this step on (row 0 of the record is the start).
COLLISIONS_FROM = 5
COLUMNS = (
    "policy",
    "mean_error",
    "tracking_error",
    "final_error",
    "time_to_reach",
    "reached",
    "speed_along",
    "coverage",
    "collisions",
    "collisions_after_5",
    "min_pair_distance",
    "alive",
)


@dataclass
class Rollout:
    """Per-step figures of ``E`` episodes: arrays ``(T + 1, E)`` (index 0 is the start), except
    ``speed_along`` ``(T, E)``; ``trail`` ``(T + 1, N, dim)`` are the positions of episode 0."""

    t: np.ndarray
    mean_error: np.ndarray
    max_error: np.ndarray
    coverage: np.ndarray
    collisions: np.ndarray
    min_pair_distance: np.ndarray
    alive: np.ndarray
    speed_along: np.ndarray
    trail: np.ndarray
    world: World


def rollout(
    config: WorldConfig,
    policy: Any,
    episodes: int,
    seed: int,
    steps: int | None = None,
    on_step: Callable[[StepResult, np.ndarray], None] | None = None,
    world: World | None = None,
) -> Rollout:
    """Run ``policy`` (``act_batch(obs) -> velocities``) on ``episodes`` envs reset with ``seed``
    for ``steps`` steps (default ``max_cycles``) through :func:`swarm_env.episodes.run_episodes`;
    no env is reset on the way. ``on_step(result, was_alive)`` sees each step's
    :class:`~swarm_env.world.StepResult`. ``world`` (``episodes`` envs of ``config``) is used
    instead of a new one when given."""
    if world is None:
        world = World(config, num_envs=episodes)
    elif world.num_envs != episodes:
        raise ValueError(f"world has {world.num_envs} envs, episodes is {episodes}")
    run = run_episodes(world, policy, seed=seed, steps=steps, on_step=on_step)
    # speed along the tangent sensed before each step, of the agents near the boundary then and alive after
    v_along = np.sum(np.diff(run.positions, axis=0) * run.tangent[:-1], axis=-1) / config.dt
    counted = run.alive[:-1] & (run.relative_error[:-1] < REACH_TOLERANCE) & run.alive[1:]
    with np.errstate(invalid="ignore"):
        speed_along = np.where(counted, v_along, 0.0).sum(axis=2) / np.where(
            counted.any(axis=2), counted.sum(axis=2), np.nan
        )
    m = run.metrics
    return Rollout(
        t=run.t[:, 0],
        mean_error=m["mean_relative_error"],
        max_error=m["max_relative_error"],
        coverage=m["coverage"],
        collisions=m["collisions"],
        min_pair_distance=m["min_pair_distance"],
        alive=m["alive"] / config.n_agents,
        speed_along=speed_along,
        trail=run.positions[:, 0],
        world=world,
    )


def _nanmean(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=float)
    finite = np.isfinite(x)
    return float(x[finite].mean()) if finite.any() else float("nan")


def summarise(r: Rollout) -> dict[str, float]:
    """The table's figures (see the module docstring) for one rollout."""
    steps = r.mean_error.shape[0] - 1
    reached_at = np.full(r.mean_error.shape[1], np.nan)
    inside = r.max_error < REACH_TOLERANCE
    for e in range(inside.shape[1]):  # over episodes, outside any hot path
        hits = np.flatnonzero(inside[:, e])
        if hits.size:
            reached_at[e] = r.t[hits[0]]
    half = max(1, steps // 2)
    finite_pairs = r.min_pair_distance[np.isfinite(r.min_pair_distance)]
    return {
        "mean_error": _nanmean(r.mean_error[1:]),
        "tracking_error": _nanmean(r.mean_error[half:]),
        "final_error": _nanmean(r.mean_error[-1]),
        "time_to_reach": _nanmean(reached_at),
        "reached": int(np.isfinite(reached_at).sum()),
        "speed_along": _nanmean(r.speed_along),
        "coverage": _nanmean(r.coverage[-1]),
        "collisions": float(r.collisions[1:].sum(axis=0).mean()),
        # pairs that start closer than min_distance are the start's fault, not the policy's
        "collisions_after_5": float(r.collisions[COLLISIONS_FROM:].sum(axis=0).mean()),
        "min_pair_distance": float(finite_pairs.min()) if finite_pairs.size else float("nan"),
        "alive": float(r.alive[-1].mean()),
    }
