"""A training-only reward term on closing speed: :class:`ClosingPenalty` (``train(...,
closing_penalty={"weight": W, "horizon": H})``).

The env's separation terms (:mod:`swarm_env.rewards`) are functions of the nearest distance
alone: a pair pays only once it is close. With ``action_scale`` 12 and ``dt`` 0.01 an agent moves
up to 0.17 a step, more than the whole ramp from ``separation_distance`` 0.1 to ``min_distance``
0.05, so two agents can go from unpaid to colliding in one step. This term pays for the approach
before the contact, the "time to collision" of crowd navigation:

| quantity | value |
| --- | --- |
| closing of a pair ``(i, j)`` | ``c = d_ij(t) - d_ij(t + 1)``, the distance they closed this step (both alive at ``t`` and ``t + 1``, and ``d_ij(t + 1)`` within the world's ``sensing_radius``: a pair the agents can sense) |
| risk of the pair | ``clip(c * H / max(d_ij(t + 1) - min_distance, 1e-9), 0, 1)`` if ``c > 0``, else 0: 1 when at this closing speed they touch within ``H`` steps |
| agent ``i``'s term | ``-W * max_j risk_ij``, added to its reward (0 for an agent not alive at both steps) |

It is not the env's reward (the env's step is untouched): it wraps the training env of a run
whose config sets ``closing_penalty``, and the run's ``config.json`` records it. No step of an
episode that just ended (the worlds of :class:`~agents.mix_env.MixVecEnv` are redrawn then) pays it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from swarm_env.rewards import living_pairs, pair_distances


def checked_closing_penalty(spec: Mapping[str, Any] | None) -> dict[str, float] | None:
    """``spec`` as ``{"weight": W, "horizon": H}`` (``horizon`` 3 steps by default), or ``None``
    for none; ``ValueError`` naming a bad key or value."""
    if spec is None:
        return None
    if not isinstance(spec, Mapping):
        raise ValueError(f"closing_penalty must be a mapping like {{'weight': 2.0, 'horizon': 3}}, got {spec!r}")
    unknown = set(spec) - {"weight", "horizon"}
    if unknown:
        raise ValueError(f"closing_penalty takes 'weight' and 'horizon', got {sorted(unknown)}")
    out = {"weight": spec.get("weight"), "horizon": spec.get("horizon", 3)}
    for key, value in out.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise ValueError(f"closing_penalty[{key!r}] must be a positive finite number, got {value!r}")
    return {k: float(v) for k, v in out.items()}


def closing_risk(before: np.ndarray, after: np.ndarray, alive: np.ndarray, min_distance: float,
                 horizon: float, radius: float = np.inf) -> np.ndarray:
    """Each agent's largest pair risk of the module table, ``(E, N)`` in ``[0, 1]``, from the
    positions ``(E, N, dim)`` before and after a step; ``alive`` ``(E, N)`` marks the agents alive
    at both, and only pairs closer than ``radius`` after the step count."""
    d1 = pair_distances(after)
    closing = pair_distances(before) - d1
    valid = living_pairs(alive) & (closing > 0) & (d1 < radius)
    gap = np.maximum(d1 - min_distance, 1e-9)
    return np.where(valid, np.minimum(closing * horizon / gap, 1.0), 0.0).max(axis=2)


def batched_worlds(venv: Any) -> list[tuple[int, Any]]:
    """``(first slot, World)`` of each batched world under ``venv``: one for a
    :class:`~swarm_env.vector.BoundaryVecEnv`, one per slot group of a
    :class:`~agents.mix_env.MixVecEnv`; ``TypeError`` naming any other env."""
    from agents.mix_env import MixVecEnv
    from swarm_env.vector import BoundaryVecEnv

    if isinstance(venv, MixVecEnv):
        return [(int(venv._bounds[m]), env.world) for m, env in enumerate(venv.worlds)]
    if isinstance(venv, BoundaryVecEnv):
        return [(0, venv.world)]
    raise TypeError(f"the closing penalty wraps a BoundaryVecEnv or a MixVecEnv, got {type(venv).__name__}")


class ClosingPenalty(VecEnvWrapper):
    """Adds the term of the module table to the rewards of ``venv`` (a
    :class:`~swarm_env.vector.BoundaryVecEnv` or a :class:`~agents.mix_env.MixVecEnv`), with
    weight ``weight`` and ``horizon`` steps."""

    def __init__(self, venv: Any, weight: float, horizon: float = 3.0) -> None:
        spec = checked_closing_penalty({"weight": weight, "horizon": horizon})
        batched_worlds(venv)  # refuses another env now, not at the first step
        super().__init__(venv)
        self.weight, self.horizon = spec["weight"], spec["horizon"]
        self._before: list[tuple[int, Any, np.ndarray, np.ndarray]] = []

    def reset(self) -> np.ndarray:
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self._before = [(s, w, w.positions.copy(), w.alive.copy()) for s, w in batched_worlds(self.venv)]
        self.venv.step_async(actions)

    def step_wait(self) -> Any:
        obs, rewards, dones, infos = self.venv.step_wait()
        rewards = np.array(rewards, dtype=np.float32)
        for start, world, before, was_alive in self._before:
            e, n = was_alive.shape
            slots = slice(start, start + e * n)
            # an agent that left this step, and every slot of an env that ended (reset, or redrawn
            # by a MixVecEnv), is done: only the rest were alive at both steps of one episode
            alive = was_alive & ~np.asarray(dones[slots]).reshape(e, n)
            if not alive.any():
                continue
            radius = getattr(world.config, "sensing_radius", np.inf)  # a world without proximity sensing: every pair
            risk = closing_risk(before, world.positions, alive, world.config.min_distance, self.horizon, radius)
            rewards[slots] -= (self.weight * risk).astype(np.float32).reshape(-1)
        return obs, rewards, dones, infos
