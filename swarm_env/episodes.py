"""The episode loop: a policy drives a batched :class:`~swarm_env.world.World`, and the loop
records what happened, step by step.

``run_episodes(world, policy, seed=0)`` resets the world with ``seed`` and steps it ``steps``
times (default ``max_cycles``), or until no agent of any env is alive; no env is reset on the
way. Each step the policy sees every agent's observation (a dead agent's is zeros) and the loop
keeps only the commands of the living agents (a dead agent's is zero). Evaluation
(:func:`agents.evaluate.rollout`), the reproduction (:func:`baselines.reproduce.run_episodes`),
``swarm-env demo`` and :mod:`benchmarks.faults` all use it.

A policy is anything with ``act_batch(obs (E, N, D)) -> velocities (E, N, dim)``; to drive each
env with its own policy, give :class:`PolicyPerEnv`.

The record, :class:`Episodes` (``T`` steps taken, ``E`` envs, ``N`` agents; index 0 of the
``T + 1`` rows is the state after the reset):

| field | shape | meaning |
| --- | --- | --- |
| ``t`` | ``(T + 1, E)`` | time |
| ``positions`` | ``(T + 1, E, N, dim)`` | positions (for trails and snapshots) |
| ``alive`` | ``(T + 1, E, N)`` | agents still in the episode |
| ``relative_error`` | ``(T + 1, E, N)`` | the env's relative error (:mod:`swarm_env.targets`) |
| ``tangent`` | ``(T + 1, E, N, dim)`` | unit tangent of the boundary at each agent's nearest point |
| ``metrics`` | name -> ``(T + 1, E)`` | :meth:`World.swarm_metrics <swarm_env.world.World.swarm_metrics>` (with ``target_metrics``, :meth:`World.metrics <swarm_env.world.World.metrics>`) |
| ``actions`` | ``(T, E, N, dim)`` | the commands given to the world (zero for dead agents), before it clips them |
| ``rewards`` | ``(T, E, N)`` | each step's rewards |
| ``speed_clipped`` | ``(T, E, N)`` | which commands the world clipped to ``v_max`` |
| ``world`` | | the world, at the end of the run |
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from swarm_env.config import is_int
from swarm_env.world import StepResult, World


class Policy(Protocol):
    """What the loop drives a world with."""

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        """Velocities ``(E, N, dim)`` for observations ``(E, N, D)``."""
        ...


class PolicyPerEnv:
    """Env ``e`` of the world driven by ``policies[e]`` (e.g. two laws side by side in one
    batched world, each seeing only its own env's observations)."""

    def __init__(self, policies: Sequence[Policy]) -> None:
        if not policies:
            raise ValueError("PolicyPerEnv needs at least one policy (one per env)")
        self.policies = list(policies)

    def reset(self) -> None:
        for p in self.policies:
            if hasattr(p, "reset"):
                p.reset()

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        if obs.shape[0] != len(self.policies):
            raise ValueError(f"observations of {obs.shape[0]} envs for {len(self.policies)} policies (one per env)")
        return np.concatenate([p.act_batch(obs[e : e + 1]) for e, p in enumerate(self.policies)])


@dataclass
class Episodes:
    """The record of :func:`run_episodes` (see the module table)."""

    t: np.ndarray
    positions: np.ndarray
    alive: np.ndarray
    relative_error: np.ndarray
    tangent: np.ndarray
    metrics: dict[str, np.ndarray]
    actions: np.ndarray
    rewards: np.ndarray
    speed_clipped: np.ndarray
    world: World

    @property
    def steps(self) -> int:
        """The number of steps taken (``T``)."""
        return self.actions.shape[0]


#: Called after every step with the step's result and the agents alive before it.
StepHook = Callable[[StepResult, np.ndarray], None]


def run_episodes(
    world: World,
    policy: Policy,
    seed: int | None = 0,
    steps: int | None = None,
    on_step: StepHook | None = None,
    target_metrics: bool = False,
) -> Episodes:
    """Reset ``world`` with ``seed``, run ``policy`` for ``steps`` steps (default the config's
    ``max_cycles``; fewer if every agent has left) and return the record (module table).

    | argument | meaning |
    | --- | --- |
    | ``world`` | the batched world, of any number of envs |
    | ``policy`` | ``act_batch(obs (E, N, D)) -> (E, N, dim)`` (:class:`PolicyPerEnv` for one per env) |
    | ``seed`` | the reset's seed (starts, random fields, faults) |
    | ``steps`` | a positive int, or None for ``max_cycles`` |
    | ``on_step`` | ``on_step(result, was_alive)`` after each step, while the world is at its end |
    | ``target_metrics`` | record :meth:`World.metrics` (the target's figures too, e.g. a level set's per-component ones) instead of :meth:`World.swarm_metrics` |
    """
    if steps is None:
        steps = world.config.max_cycles
    elif not (is_int(steps) and steps >= 1):
        raise ValueError(f"steps must be a positive int or None (the config's max_cycles), got {steps!r}")
    world.reset(seed=seed)
    if hasattr(policy, "reset"):  # a policy with a memory starts a new episode
        policy.reset()
    states: dict[str, list[np.ndarray]] = {k: [] for k in ("t", "positions", "alive", "relative_error", "tangent")}
    metrics: dict[str, list[np.ndarray]] = {}
    actions, rewards, clipped = [], [], []

    def record() -> None:
        s = world.sensing
        for key, value in (
            ("t", world.t), ("positions", world.positions), ("alive", world.alive),
            ("relative_error", s.relative_error), ("tangent", s.sample.tangent),
        ):
            states[key].append(np.array(value, copy=True))
        for key, value in (world.metrics() if target_metrics else world.swarm_metrics()).items():
            metrics.setdefault(key, []).append(np.asarray(value, dtype=float))

    record()
    for _ in range(int(steps)):
        was_alive = world.alive.copy()
        # checked before the mask, so that a wrong shape is named rather than broadcast
        command = np.where(was_alive[..., None], world.check_actions(policy.act_batch(world.observe())), 0.0)
        result = world.step(command)
        if on_step is not None:
            on_step(result, was_alive)
        actions.append(command)
        rewards.append(np.array(result.rewards, copy=True))
        clipped.append(np.array(result.speed_clipped, copy=True))
        record()
        if not world.alive.any():
            break
    e, n, dim = world.positions.shape
    return Episodes(
        **{k: np.stack(v) for k, v in states.items()},
        metrics={k: np.stack(v) for k, v in metrics.items()},
        actions=np.stack(actions) if actions else np.zeros((0, e, n, dim)),
        rewards=np.stack(rewards) if rewards else np.zeros((0, e, n)),
        speed_clipped=np.stack(clipped) if clipped else np.zeros((0, e, n), dtype=bool),
        world=world,
    )
