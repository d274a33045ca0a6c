"""Imitation as a first stage: a policy's weights fitted to scripted teachers (``python -m agents.imitation``).

Reinforcement learning from the shipped generalist's weights has not found a policy that tracks
the flow-carried worlds and the crowded N = 100 swarm while keeping its agents apart
(:doc:`/guides/generalist`). The scripted laws behind the separation shield do both on several of
those worlds, by a rule. This module fits the learned policy's actions to theirs (DAgger, Ross et
al. 2011), so that reinforcement learning can start from there. The teachers are a training
signal only: the fitted policy is the same network, reads the env's own observation, and runs
with no law and no shield inside.

Each world of the mixture has its teacher (:data:`TEACHERS`, :func:`teacher_spec`), the law with
the lower mean error behind the shield on the validation worlds (4 episodes each, the runs'
validation seeds, never the benchmark's):

| worlds | teacher | measured on validation (error, collisions from step 5) |
| --- | --- | --- |
| the paper's field and the moving fields, N = 10-50 | ``snake+shield`` | 1.02-1.30%, 0 (``swarm_n25``: 1.02%) |
| the same at N = 100 | ``gradient-tangent+shield`` | 0.16%, 0 (the snake: 5.40%) |
| ``random_field``, ``ellipse``, ``split_merge`` | ``gradient-tangent+shield`` | 0.24%, 1.07%, 0.47%; 0 |
| ``gyre``, ``random_gyre`` | ``gradient-tangent+shield`` | 22.5%, 2.5; 93.6%, 6.5 (the snake: 69.6%, 96.9%) |
| 3D: the sphere, moving and deforming sphere | :data:`START`, the fitted policy's own start, frozen | ``generalist_3d_stage1``: 0.12%, 0.12%, 0.18%; at most 0.2 collisions (``snake+shield``: 0.109% and 0.202% on the static and deforming spheres) |
| 3D: the curve | ``gradient-tangent+shield`` | 0.072%, 0 (the snake 0.154%; ``generalist_3d_stage1`` 0.871%) |

``docs/generalist/compare/imitation/teachers.py`` measures the rows (``teachers.md``; with ``--3d``,
``teachers_3d.md``: there the start is ahead of the snake behind the shield on the moving and deforming
spheres, 0.12% and 0.18% against 0.15% and 0.20%, and 0.01 points behind on the static one).

The faults are laid over the worlds as in training, and the teacher acts on the faulty
observation the student gets.

One round of :func:`distil`:

1. :func:`collect`: step the mixture's worlds (:class:`agents.world_mix.WorldMixVecEnv`) for
   ``steps`` steps. Each living agent's observation in the student's frame is kept with its
   teacher's command for the same state, read from the world observation
   (``sensed`` of :class:`swarm_env.vector.BoundaryVecEnv`) and written as the action that decodes to it
   (:func:`swarm_env.frames.encode_velocity`). In round 0 the teachers' commands step the worlds.
   In the later rounds the student's do, so the data covers the states the student reaches
   (DAgger).
2. :func:`fit`: minimise the mean squared error between the policy's mean action and the
   teacher's, over everything collected so far, for ``epochs`` passes (Adam, minibatches).

Six options change the data, its weight, its labels and the network. The 2D recipe uses
``link_order``, the one that moved every seed outside the spread of the recipe without it
(``docs/generalist/compare/imitation/link_order/``, and the guide's "Labelled links"), and
``near_weight`` 4 with ``approach`` 15, which together moved the pick's three seeds' log-error
scores above every run without them (``docs/generalist/compare/imitation/near_weight/``, and the
guide's "Near a neighbour"; three more seeds fall back among those runs,
``docs/generalist/compare/imitation/recipe_seeds/``); ``balance`` and ``margins`` did not help (``docs/generalist/compare/imitation/variants/``), nor did
``action_noise`` (``docs/generalist/compare/imitation/action_noise/``):

| option | what it does |
| --- | --- |
| ``balance`` (``--balance B``) | weighs each sample in the loss so that a world group (:func:`group_name`: the world and its size) of ``c`` samples weighs ``c ** (1 - B)`` in all (:func:`sample_weights`): 0 as collected, 1 every group alike |
| ``link_order`` (``--link-order``) | fits the start's network with its link slots labelled (:func:`agents.encoders.with_link_order`): the ring snake weighs a link by its place on the ring |
| ``near_weight`` (``--near-weight W``) | weighs each sample whose agent has a living neighbour closer than :data:`NEAR_KEEP` ``min_distance`` (the shield's default keep) ``W`` times its group's others (:func:`near_flags`, :func:`sample_weights`): the states where the shielded teachers turn away |
| ``approach`` (``--approach K``) | on the worlds the snake teaches, but those under a fault of :data:`APPROACH_KEEPS` (lag), the start behind the shield teaches the first ``K`` steps of each episode instead (:func:`teacher_actions`): the reinforcement-learned start approaches from the ring faster than the snake |
| ``action_noise`` (``--action-noise S``) | steps the worlds with Gaussian noise of standard deviation ``S`` added to each action component (the teachers' in round 0, the student's after; clipped to ``[-1, 1]``), the labels staying the teachers' for the states reached (DART, Laskey et al. 2017): the data then cover the drift away from the path and its recovery (:func:`collect`) |
| ``margins`` (``--margin lag=4``) | the shield margin of the teachers behind the shield on worlds of a fault kind (:func:`make_teacher`; 2 otherwise): under actuation lag the shielded snake keeps its agents apart at 4 (``margins.md`` there) |

The result is a run directory as :mod:`agents.train` writes one: ``config.json`` (the start's
config with an ``imitation`` record) and ``last/`` (weights plus JSON), with the policy after each
earlier round in ``rounds/round_<r>/`` (so one run of seven rounds also measures five). So ``python -m
agents.recipes --runs DIR`` validates it, and ``swarm-env train --warm-start ppo:DIR@last`` trains
on from it.
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.recipes import IMITATION_RECIPES
from swarm_env.checks import is_int, is_real

#: The teacher that is the fitted policy's own start, frozen: it keeps what the start does well.
START = "start"
#: Each draw label's teacher by dimension, ``{dim: {label: ((largest N, spec), ...)}}`` in
#: increasing N: the first entry whose N is at least the world's (see the module table).
TEACHERS: dict[int, dict[str, tuple[tuple[int, str], ...]]] = {
    2: {
        "swarm": ((50, "snake+shield"), (100, "gradient-tangent+shield")),
        "moving_a010": ((50, "snake+shield"), (100, "gradient-tangent+shield")),
        "moving_a015": ((50, "snake+shield"), (100, "gradient-tangent+shield")),
        "random_field": ((100, "gradient-tangent+shield"),),
        "ellipse": ((100, "gradient-tangent+shield"),),
        "split_merge": ((100, "gradient-tangent+shield"),),
        "gyre": ((100, "gradient-tangent+shield"),),
        "random_gyre": ((100, "gradient-tangent+shield"),),
    },
    3: {
        "surface": ((125, START),),
        "moving": ((125, START),),
        "deforming": ((125, START),),
        "curve": ((14, "gradient-tangent+shield"),),
    },
}


def teacher_spec(kind: str, n_agents: int, dim: int = 2) -> str:
    """The teacher of a ``dim``-D mixture world (``kind`` as
    ``kinds_now`` of :class:`agents.mix_env.MixVecEnv` names it, ``label/fault``; a ``<label>_long`` draw
    is its label's) with ``n_agents`` agents; ``ValueError`` naming the labels :data:`TEACHERS` knows."""
    if dim not in TEACHERS:
        raise ValueError(f"no teachers in {dim}D; they are for dim {sorted(TEACHERS)}")
    table = TEACHERS[dim]
    label = kind.split("/")[0].removesuffix("_long")
    if label not in table:
        raise ValueError(f"no teacher for the world {kind!r}; the {dim}D teachers know {sorted(table)}")
    for largest, spec in table[label]:
        if n_agents <= largest:
            return spec
    raise ValueError(f"no teacher for {label!r} at N = {n_agents}; its teachers go up to N = {table[label][-1][0]}")


#: The shipped models made by imitation, as keyword arguments of :func:`distil`: ``python -m
#: agents.imitation --recipe NAME --seed S --out DIR`` retrains one (only ``--seed``, ``--out`` and
#: ``--threads`` may be given beside it). The data lives in :mod:`agents.recipes` beside the training
#: recipes, which name these when asked for one.
RECIPES: dict[str, dict[str, Any]] = IMITATION_RECIPES


#: what ``config.json`` says about the keys outside its ``imitation`` record
START_RUN_NOTE = ("the keys outside 'imitation' (but seed, train_mix and warm_start) are the start's training run's, "
                  "its PPO settings, steps and versions among them, kept so that the policy loads and validates as "
                  "that run's policy does")


@dataclass
class Demonstrations:
    """Observations ``(M, D)`` in the student's frame and the teacher's actions ``(M, dim)`` for
    them, with the agent-steps of each world kind (``label/fault``). ``groups`` ``(M,)`` indexes
    each sample's world group in ``group_names`` (:func:`group_name`: the world and its size, the
    unit :func:`sample_weights` balances); ``None`` puts every sample in one group. ``near``
    ``(M,)`` is True where the sample's agent had a living neighbour within :data:`NEAR_KEEP`
    ``min_distance`` (:func:`near_flags`; ``None``: not recorded)."""

    obs: np.ndarray
    actions: np.ndarray
    kinds: Counter
    groups: np.ndarray | None = None
    group_names: tuple[str, ...] = ()
    near: np.ndarray | None = None

    def __add__(self, other: Demonstrations) -> Demonstrations:
        names = tuple(dict.fromkeys(self.group_names + other.group_names))
        groups = None
        if self.groups is not None and other.groups is not None:
            remap = np.array([names.index(g) for g in other.group_names], dtype=np.int32)
            groups = np.concatenate([self.groups, remap[other.groups]])
        near = None
        if self.near is not None and other.near is not None:
            near = np.concatenate([self.near, other.near])
        return Demonstrations(np.concatenate([self.obs, other.obs]), np.concatenate([self.actions, other.actions]),
                              self.kinds + other.kinds, groups, names if groups is not None else (), near)


def group_name(kind: str, n_agents: int) -> str:
    """The group a sample of world ``kind`` (``label/fault``) with ``n_agents`` agents is balanced
    in: its label (a ``<label>_long`` draw is its label's) and size, ``label@N``; the faults share
    their world's group."""
    return f"{kind.split('/')[0].removesuffix('_long')}@{n_agents}"


def check_balance(balance: float) -> None:
    """``ValueError`` unless ``balance`` is a number in ``[0, 1]`` (:func:`sample_weights`)."""
    if isinstance(balance, bool) or not (isinstance(balance, int | float) and np.isfinite(balance) and 0.0 <= balance <= 1.0):
        raise ValueError(f"balance must be a number in [0, 1] (0: as collected, 1: every world group alike), got {balance!r}")


#: A sample is near (:func:`near_flags`) when its agent's nearest living neighbour is closer than
#: this many ``min_distance``: the separation shield's default keep (:func:`agents.shield.shielded`),
#: the distance inside which the shielded teachers turn their commands away from a neighbour (the
#: same 2 under ``margins``, which widen the keep of some teachers only).
NEAR_KEEP = 2.0
#: The largest ``near_weight``: far beyond any useful weight, and far below where the float32
#: weights would lose the far samples.
NEAR_WEIGHT_MAX = 1e6


def near_flags(world: Any) -> np.ndarray:
    """``(E * N,)`` True for each slot of the batched ``world`` (a :class:`swarm_env.world.World`)
    whose agent is alive and has a living neighbour closer than :data:`NEAR_KEEP` times
    ``min_distance`` (:func:`swarm_env.kernels.nearest_k`, the env's neighbour search, within that
    radius: none there reads ``inf``)."""
    from swarm_env.kernels import nearest_k

    keep = NEAR_KEEP * world.config.min_distance
    _, distance, _ = nearest_k(world.positions, world.alive, 1, keep)
    return ((distance[..., 0] < keep) & world.alive).reshape(-1)


def check_near_weight(near_weight: float) -> None:
    """``ValueError`` unless ``near_weight`` is a real number in ``[1, NEAR_WEIGHT_MAX]`` (:func:`sample_weights`)."""
    if not (is_real(near_weight) and np.isfinite(near_weight) and 1.0 <= near_weight <= NEAR_WEIGHT_MAX):
        raise ValueError(f"near_weight must be a finite number in [1, {NEAR_WEIGHT_MAX:g}] (1: near samples weigh as the rest), "
                         f"got {near_weight!r}")


def sample_weights(demos: Demonstrations, balance: float, near_weight: float = 1.0) -> np.ndarray | None:
    """Each sample's weight in the fit's loss, mean 1: a group of ``c`` samples weighs
    ``c ** (1 - balance)`` in all, so ``balance`` 0 weighs every sample alike and 1 every group
    alike; then a near sample (``demos.near``) weighs ``near_weight`` times its group's others.
    ``None`` for ``balance`` 0 and ``near_weight`` 1: the data as collected, where a slot of 100
    agents gives ten times the samples of a slot of 10. ``ValueError`` for a ``balance`` outside
    ``[0, 1]``, a ``near_weight`` below 1, or either one asked of data without the groups or near
    flags it needs."""
    check_balance(balance)
    check_near_weight(near_weight)
    if balance == 0.0 and near_weight == 1.0:
        return None
    weights = np.ones(len(demos.obs))
    if balance > 0.0:
        if demos.groups is None:
            raise ValueError("balance above 0 needs each sample's world group (Demonstrations.groups), and these data have none")
        counts = np.bincount(demos.groups, minlength=len(demos.group_names)).astype(np.float64)
        weights = counts[demos.groups] ** -balance
    if near_weight > 1.0:
        if demos.near is None:
            raise ValueError("near_weight above 1 needs each sample's near flag (Demonstrations.near), and these data have none")
        if np.shape(demos.near) != (len(demos.obs),):
            raise ValueError(f"Demonstrations.near must hold one flag per sample, shape ({len(demos.obs)},), got {np.shape(demos.near)}")
        weights = np.where(demos.near, near_weight * weights, weights)
    return (weights / weights.mean()).astype(np.float32)


def mean_action(policy: Any, obs: np.ndarray) -> np.ndarray:
    """The policy's deterministic action for ``obs`` ``(M, D)``, clipped to the action space."""
    import torch

    with torch.no_grad():
        mean = policy.get_distribution(torch.as_tensor(obs, dtype=torch.float32)).distribution.mean
    return np.clip(mean.numpy(), -1.0, 1.0)


def check_margins(margins: Mapping[str, float] | None) -> dict[str, float]:
    """``margins`` (fault kind: shield margin, :func:`teacher_actions`) as a dict; ``ValueError``
    naming a key that is not a fault kind of :mod:`agents.fault_mix`, or a margin below 1."""
    from agents.fault_mix import FAULT_KINDS
    from swarm_env.shield import check_margin

    margins = dict(margins or {})
    if unknown := sorted(k for k in margins if k not in FAULT_KINDS):
        raise ValueError(f"margins name no fault kind {unknown}; the kinds are {list(FAULT_KINDS)}")
    return {k: check_margin(v) for k, v in margins.items()}


def make_teacher(spec: str, kind: str, world: Any, margins: Mapping[str, float] | None = None) -> Any:
    """The teacher ``spec`` (:func:`teacher_spec`) for a world of kind ``label/fault``: a
    ``<law>+shield`` keeps ``margins[fault]`` times ``min_distance`` (the shield's default, 2,
    for a fault not named)."""
    from agents.backends import SHIELD_SUFFIX, make_any_policy
    from agents.shield import shielded

    fault = kind.partition("/")[2]
    if spec.endswith(SHIELD_SUFFIX) and fault in (margins or {}):
        return shielded(make_any_policy(spec.removesuffix(SHIELD_SUFFIX), world), world, margins[fault])
    return make_any_policy(spec, world)


#: The teacher whose approach ``approach`` (:func:`teacher_actions`) hands to the start behind the
#: shield: the snake approaches from the ring more slowly than the reinforcement-learned start.
APPROACH_OF = "snake+shield"
#: The fault kinds whose worlds keep the snake's approach: under actuation lag the start behind the
#: shield collides in the approach (with it teaching the first 15 steps, the validation
#: ``fault_lag`` collides 2.75 times an episode, against the snake's 0.75 alone;
#: ``docs/generalist/compare/imitation/approach/ceiling.md``).
APPROACH_KEEPS = ("lag",)


class Handover:
    """A policy made of two: ``first`` acts for the first ``steps`` steps of each episode of
    ``world`` (a :class:`swarm_env.world.World`, by its step counter, so the handover comes again
    after each reset), ``then`` after. ``then`` acts on every step and ``first`` on the steps it
    commands, so a ``then`` with a memory has the episode's past when it takes over. The teacher
    that ``approach`` fits (:func:`teacher_actions`);
    ``docs/generalist/compare/imitation/approach/ceiling.py`` measures it as a policy."""

    def __init__(self, first: Any, then: Any, world: Any, steps: int) -> None:
        if not (is_int(steps) and steps >= 0):
            raise ValueError(f"steps must be an int >= 0 (the steps of an episode first commands), got {steps!r}")
        self.first, self.then, self.world, self.steps = first, then, world, int(steps)

    def reset(self) -> None:
        for policy in (self.first, self.then):
            if hasattr(policy, "reset"):
                policy.reset()

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        """``then``'s velocities ``(E, N, dim)`` for ``obs``, but ``first``'s in the envs still
        in their first ``steps`` steps."""
        velocity = self.then.act_batch(obs)
        early = self.world.steps < self.steps
        if early.any():
            velocity = np.where(early[:, None, None], self.first.act_batch(obs), velocity)
        return velocity


def check_approach(approach: int) -> None:
    """``ValueError`` unless ``approach`` is an int of at least 0 (steps; :func:`teacher_actions`)."""
    if not (is_int(approach) and approach >= 0):
        raise ValueError(f"approach must be an int >= 0 (the steps of an episode the start teaches; 0: none), got {approach!r}")


#: The largest ``action_noise``: a standard deviation of the whole action range.
ACTION_NOISE_MAX = 1.0


def check_action_noise(action_noise: float) -> None:
    """``ValueError`` unless ``action_noise`` is a real number in ``[0, ACTION_NOISE_MAX]`` (:func:`collect`)."""
    if not (is_real(action_noise) and np.isfinite(action_noise) and 0.0 <= action_noise <= ACTION_NOISE_MAX):
        raise ValueError(f"action_noise must be a finite number in [0, {ACTION_NOISE_MAX:g}] (the standard deviation of the "
                         f"noise on each action component; 0: none), got {action_noise!r}")


def teacher_actions(env: Any, teachers: dict[int, tuple[Any, ...]], start: str | None = None,
                    margins: Mapping[str, float] | None = None, approach: int = 0) -> np.ndarray:
    """Every slot's teacher action ``(slots, dim)`` for the worlds of ``env`` (a
    :class:`~agents.mix_env.MixVecEnv`) now; ``teachers`` keeps each world's teacher by slot,
    made anew when the slot's world is redrawn. ``start`` is the policy spec the teacher
    :data:`START` names; ``margins`` the shield margins by fault kind (:func:`make_teacher`).
    On a world whose teacher is :data:`APPROACH_OF` and whose fault is not in
    :data:`APPROACH_KEEPS`, the first ``approach`` steps of its episode are taught by ``start``
    behind the shield instead (the approach from the ring; a :class:`Handover`)."""
    from agents.backends import SHIELD_SUFFIX
    from swarm_env.frames import encode_velocity

    out = []
    for m, world_env in enumerate(env.worlds):
        if m not in teachers or teachers[m][0] is not world_env:
            kind, world = env.kinds_now[m], world_env.world
            spec = teacher_spec(kind, world_env.n_agents, world_env.config.dim)
            if spec == START:
                if start is None:
                    raise ValueError(f"the teacher of {kind!r} is the start policy, and none was given")
                spec = start
            teacher = make_teacher(spec, kind, world, margins)
            if approach and spec == APPROACH_OF and kind.partition("/")[2] not in APPROACH_KEEPS:
                if start is None:
                    raise ValueError("approach needs the start policy, and none was given")
                teacher = Handover(make_teacher(start + SHIELD_SUFFIX, kind, world, margins), teacher, world, approach)
            teachers[m] = (world_env, teacher)
        velocity = teachers[m][1].act_batch(world_env.sensed)
        labels = encode_velocity(velocity, world_env.normal, world_env.action_scale, world_env.action_power)
        out.append(labels.reshape(-1, velocity.shape[-1]))
    return np.concatenate(out)


def collect(mixture: str, env_kwargs: Mapping[str, Any], overrides: Mapping[str, Any], steps: int, seed: int,
            student: Any = None, start: str | None = None, margins: Mapping[str, float] | None = None,
            approach: int = 0, action_noise: float = 0.0) -> Demonstrations:
    """``steps`` steps of the mixture's worlds (seeded ``seed``), stepped by the teachers'
    actions, or by ``student``'s (a policy network) when given, each component plus Gaussian noise
    of standard deviation ``action_noise`` (seeded from ``seed``; clipped to ``[-1, 1]``, the
    action space); every living agent's observation
    with its teacher's action (``start``: the spec of the teacher :data:`START`; ``margins``:
    the teachers' shield margins by fault kind, :func:`make_teacher`; ``approach``: the steps
    the start teaches on the snake's worlds, :func:`teacher_actions`), its world group and its
    near flag (:func:`near_flags`)."""
    from agents.world_mix import WorldMixVecEnv

    check_action_noise(action_noise)
    env = WorldMixVecEnv(mixture, seed=seed, env_kwargs=env_kwargs, overrides=overrides)
    obs = env.reset()
    noise = np.random.default_rng([seed, 1]) if action_noise else None
    teachers: dict[int, tuple[Any, ...]] = {}
    xs, ys, gs, near, kinds, names = [], [], [], [], Counter(), {}
    for _ in range(steps):
        labels = teacher_actions(env, teachers, start, margins, approach)
        alive = np.concatenate([w.slot_mask for w in env.worlds])
        xs.append(obs[alive].astype(np.float32))
        ys.append(labels[alive])
        near.append(np.concatenate([near_flags(w.world) for w in env.worlds])[alive])
        codes = []
        for kind, w in zip(env.kinds_now, env.worlds, strict=True):
            kinds[kind] += int(w.slot_mask.sum())
            codes.append(names.setdefault(group_name(kind, w.n_agents), len(names)))
        gs.append(np.repeat(np.array(codes, dtype=np.int32), [w.slot_mask.size for w in env.worlds])[alive])
        act = labels if student is None else mean_action(student, obs)
        if noise is not None:
            act = np.clip(act + noise.normal(0.0, action_noise, act.shape), -1.0, 1.0).astype(np.float32)
        obs, _, _, _ = env.step(act)
    env.close()
    return Demonstrations(np.concatenate(xs), np.concatenate(ys), kinds, np.concatenate(gs), tuple(names), np.concatenate(near))


def fit(policy: Any, demos: Demonstrations, epochs: int, batch_size: int = 4096, learning_rate: float = 3e-4,
        seed: int = 0, balance: float = 0.0, near_weight: float = 1.0) -> list[float]:
    """Fit ``policy``'s mean action to the teachers' (mean squared error, Adam) for ``epochs``
    passes over ``demos`` in shuffled minibatches, each sample weighted by :func:`sample_weights`
    with ``balance`` and ``near_weight``; returns each pass's mean (weighted) loss. ``log_std`` and
    the critic's own layers get no loss, but the encoder is shared with the critic
    (:class:`agents.encoders.SwarmPolicy`), so the critic's input moves with the fit: a PPO run
    from the result starts with a critic that no longer fits its features."""
    import torch

    weights = sample_weights(demos, balance, near_weight)
    optimiser = torch.optim.Adam(policy.parameters(), lr=learning_rate)
    obs, target = torch.as_tensor(demos.obs), torch.as_tensor(demos.actions)
    weight = None if weights is None else torch.as_tensor(weights)
    generator = torch.Generator().manual_seed(seed)
    losses = []
    policy.set_training_mode(True)
    try:
        for _ in range(epochs):
            order, total = torch.randperm(len(obs), generator=generator), 0.0
            for start in range(0, len(obs), batch_size):
                batch = order[start:start + batch_size]
                mean = policy.get_distribution(obs[batch]).distribution.mean
                squared = (mean - target[batch]) ** 2
                loss = torch.mean(squared if weight is None else squared * weight[batch, None])
                optimiser.zero_grad()
                loss.backward()
                optimiser.step()
                total += float(loss.detach()) * len(batch)
            losses.append(total / len(obs))
    finally:
        policy.set_training_mode(False)
    return losses


def distil(out: str | Path, start: str = "pretrained:generalist_2d_stage2", *, mixture: str = "generalist_2d_long100",
           rounds: int = 5, steps: int = 4000, epochs: int = 3, learning_rate: float = 1e-3, balance: float = 0.0,
           margins: Mapping[str, float] | None = None, link_order: bool = False, near_weight: float = 1.0, approach: int = 0,
           action_noise: float = 0.0, seed: int = 0, threads: int = 2) -> Path:
    """DAgger from the policy ``start`` (a warm-start spec, :mod:`agents.warm_start`) on
    ``mixture``'s worlds: ``rounds`` rounds of :func:`collect` (``steps`` steps each; the teachers
    step round 0, the student the rest) and :func:`fit` (``epochs`` passes over all data so far,
    weighted by world group with ``balance`` and near a neighbour by ``near_weight``,
    :func:`sample_weights`; the teachers behind the
    shield keep ``margins[fault]`` on a world of that fault kind, :func:`make_teacher`; the start
    behind the shield teaches the first ``approach`` steps of the snake's worlds,
    :func:`teacher_actions`; the worlds are stepped with ``action_noise``, :func:`collect`). With
    ``link_order`` the fit starts from the start's network with its link slots labelled
    (:func:`agents.encoders.with_link_order`, acting as the start at first). Writes the run directory
    ``out`` (module docstring) and returns it."""
    from agents.encoders import with_link_order
    from agents.runs import check_count, set_threads, world_overrides
    from agents.safe_policy import export_policy, load_network
    from agents.warm_start import checked_warm_start, policy_directory, trained_config
    from agents.world_mix import WorldMixVecEnv
    from swarm_env.checks import check_seed

    for name, value in (("rounds", rounds), ("steps", steps), ("epochs", epochs)):
        check_count(name, value)
    check_seed(seed, optional=False)
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ValueError(f"out {str(out)!r} exists and is not an empty directory: name a new run directory")
    set_threads(threads)
    record = checked_warm_start(start)
    config = trained_config(start)
    if config is None:
        raise ValueError(f"{start!r} has no config.json of the run that trained it: imitation reads its env settings there")
    policy, normalisation = load_network(policy_directory(start))
    if normalisation is not None:
        raise ValueError(f"{start!r} normalises its observations; imitation fits a policy that reads them raw (deepsets)")
    if not isinstance(link_order, bool):
        raise ValueError(f"link_order must be True or False, got {link_order!r}")
    if link_order and not getattr(policy.features_extractor, "link_order", False):
        policy = with_link_order(policy)  # a ValueError naming the network it cannot label
    if not (np.isfinite(learning_rate) and learning_rate > 0):
        raise ValueError(f"learning_rate must be a positive number, got {learning_rate!r}")
    check_balance(balance)
    check_near_weight(near_weight)
    check_approach(approach)
    check_action_noise(action_noise)
    approach, near_weight, action_noise = int(approach), float(near_weight), float(action_noise)  # plain numbers for config.json
    margins = check_margins(margins)
    env_kwargs, overrides = config["env_kwargs"], world_overrides(config)
    probe = WorldMixVecEnv(mixture, seed=0, env_kwargs=env_kwargs, overrides=overrides)
    dim = probe.worlds[0].config.dim
    if probe.observation_space.shape != policy.observation_space.shape:
        raise ValueError(f"the worlds of mixture {mixture!r} give observations of shape {probe.observation_space.shape}, "
                         f"the policy {start!r} reads {policy.observation_space.shape}: a {dim}D mixture for a policy of other worlds?")
    probe.close()
    started, data, log = time.perf_counter(), None, []
    for r in range(rounds):
        demos = collect(mixture, env_kwargs, overrides, steps, seed=seed * 1000 + r, student=None if r == 0 else policy,
                        start=start, margins=margins, approach=approach, action_noise=action_noise)
        data = demos if data is None else data + demos
        losses = fit(policy, data, epochs, learning_rate=learning_rate, seed=seed * 1000 + r, balance=balance,
                     near_weight=near_weight)
        log.append({"round": r, "stepped_by": "teachers" if r == 0 else "student", "samples": len(data.obs),
                    "losses": [round(x, 6) for x in losses], "seconds": round(time.perf_counter() - started, 1)})
        print(json.dumps(log[-1]), flush=True)
        if r < rounds - 1:
            export_policy(policy, out / "rounds" / f"round_{r}", None, "ppo")
    export_policy(policy, out / "last", None, "ppo")
    config.pop("finished", None)
    config |= {"seed": seed, "train_mix": mixture, "warm_start": record, "imitation": {
        "teachers": {k: [list(t) for t in v] for k, v in TEACHERS[dim].items()}, "rounds": rounds, "steps": steps,
        "epochs": epochs, "learning_rate": learning_rate, "balance": balance, "margins": margins, "link_order": link_order,
        "near_weight": near_weight, "approach": approach, "action_noise": action_noise, "near": round(float(data.near.mean()), 6), "kinds": dict(sorted(data.kinds.items())),
        "groups": dict(sorted(zip(data.group_names, np.bincount(data.groups).tolist(), strict=True))), "log": log,
        "seconds": round(time.perf_counter() - started, 1), "threads": threads, "note": START_RUN_NOTE}}
    (out / "config.json").write_text(json.dumps(config, indent=2))
    return out


def plot_losses(runs: Sequence[str | Path], labels: Sequence[str], out: str | Path) -> Path:
    """The imitation loss of each run (its ``config.json``'s ``imitation`` log), pass by pass over
    the rounds, one line per run, with the rounds' starts marked; written to ``out`` (a PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    starts: set[float] = set()  # every run's, as runs may differ in rounds and passes
    for run, label in zip(runs, labels, strict=True):
        log = json.loads((Path(run) / "config.json").read_text())["imitation"]["log"]
        losses = [x for r in log for x in r["losses"]]
        ax.plot(np.arange(1, len(losses) + 1), losses, marker="o", markersize=3, label=label)
        starts |= set((np.cumsum([len(r["losses"]) for r in log[:-1]]) + 0.5).tolist())
    for x in sorted(starts):
        ax.axvline(x, color="0.85", linewidth=0.8, zorder=0)
    ax.set_xlabel("pass over the data (grey lines: a new round's data, stepped by the student)")
    ax.set_ylabel("mean squared action error")
    ax.set_yscale("log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return Path(out)


def _margin_item(text: str) -> tuple[str, float]:
    """One ``--margin FAULT=M`` as ``(fault, margin)`` (the fault kind and margin are checked by
    :func:`check_margins`)."""
    fault, sep, value = text.partition("=")
    try:
        if sep:
            return fault, float(value)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(f"{text!r}: expected FAULT=M, a fault kind and a number, e.g. lag=4")


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agents.imitation --out DIR [--recipe NAME | --start SPEC --mixture NAME --rounds R --steps S
    --epochs K --learning-rate LR --balance B --margin FAULT=M... --link-order --near-weight W --approach K --action-noise S] [--seed S] [--threads T]``: :func:`distil` into ``DIR``."""
    parser = argparse.ArgumentParser(prog="python -m agents.imitation", description=__doc__.split("\n\n")[0] if __doc__ else None)
    parser.add_argument("--out", required=True, help="the run directory to write")
    parser.add_argument("--recipe", default=None, choices=sorted(RECIPES),
                        help="a shipped model's imitation stage (RECIPES); only --seed, --out and --threads beside it")
    parser.add_argument("--start", default=None, help="the policy fitted (a warm-start spec; default pretrained:generalist_2d_stage2)")
    parser.add_argument("--mixture", default=None, help="the worlds the data comes from (default generalist_2d_long100)")
    parser.add_argument("--rounds", type=int, default=None, help="rounds of collection and fitting (default 5)")
    parser.add_argument("--steps", type=int, default=None, help="steps of the mixture's worlds a round (default 4000)")
    parser.add_argument("--epochs", type=int, default=None, help="passes over the data after each round (default 3)")
    parser.add_argument("--learning-rate", type=float, default=None, help="Adam's step size (default 1e-3)")
    parser.add_argument("--balance", type=float, default=None,
                        help="weigh the world groups in the loss: 0 as collected (default), 1 every group alike")
    parser.add_argument("--margin", action="append", default=None, metavar="FAULT=M", type=_margin_item,
                        help="the teachers' shield margin on worlds of a fault kind, e.g. lag=4 (repeatable; default 2)")
    parser.add_argument("--link-order", action="store_true", default=None,
                        help="label the start's link slots in its encoder before the fit (agents.encoders.with_link_order)")
    parser.add_argument("--near-weight", type=float, default=None,
                        help=f"weigh each sample whose agent is within {NEAR_KEEP:g} min_distance of a neighbour W times (default 1)")
    parser.add_argument("--approach", type=int, default=None, metavar="K",
                        help=f"the start behind the shield teaches the first K steps of each episode of the worlds {APPROACH_OF} teaches, "
                             f"but those under {', '.join(APPROACH_KEEPS)} (default 0)")
    parser.add_argument("--action-noise", type=float, default=None, metavar="S",
                        help="step the worlds with Gaussian noise of standard deviation S in [0, 1] (action units) on each "
                             "action component, clipped to [-1, 1]; the labels stay the teachers' (default 0)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    given = {k: v for k, v in vars(args).items() if k in ("start", "mixture", "rounds", "steps", "epochs", "learning_rate", "balance", "link_order", "near_weight", "approach", "action_noise")
             and v is not None}
    if args.margin is not None:
        given["margins"] = dict(args.margin)
    if args.recipe is not None and given:
        parser.error(f"--recipe {args.recipe} is the whole call; drop {', '.join('--' + k.removesuffix('s' if k == 'margins' else '').replace('_', '-') for k in given)}")
    kwargs = dict(RECIPES[args.recipe]) if args.recipe is not None else given
    try:
        out = distil(args.out, **kwargs, seed=args.seed, threads=args.threads)
    except ValueError as exc:
        parser.error(str(exc))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
