"""The batched world: positions ``(envs, agents, dim)``, one forward-Euler step, sensing.

This class knows nothing of PettingZoo, Gymnasium or SB3; the adapters in
:mod:`swarm_env.boundary_v1`, :mod:`swarm_env.central` and :mod:`swarm_env.vector` translate its
arrays into their APIs. Data flows one way: config -> world -> observations -> policy -> actions
-> world.

Kinematics are first order, as in every law of the paper: the action of agent ``i`` is its
velocity ``dx_i/dt``; its norm is clipped to ``v_max`` (the vehicle's speed limit) and the position
advances by forward Euler, ``x <- x + dt * v``.

The world holds the state and schedules the stages of a step; it computes nothing itself. The
stages are the compiled functions of :mod:`swarm_env.kernels` (each written once, for one env),
the targets of :mod:`swarm_env.targets`, the links of :mod:`swarm_env.topology` and the draws of
:mod:`swarm_env.faults`:

| step of :meth:`World.step` | fused schedule | staged schedule |
| --- | --- | --- |
| actuator lag (if any) | :func:`swarm_env.faults.lagged_velocity` | same |
| draws: failures, sensor noise | :func:`swarm_env.faults.step_draws` | same |
| Euler step, termination, clock, field, target, relative error, neighbours, rewards, noise, observation | one pass per env, :func:`swarm_env.kernels.fused_world_step` (a bump field with a circle or sphere target; the carried puffs with a level-set target) | each stage over all envs (its batch kernel); any target's ``evaluate`` |
| links, after agents left | the topology part's ``links``, then the observation refilled | rebuilt before sensing |
| links of a dynamic topology (``sensed``), every step | its ``sensed_links`` from the sensed ``grad C`` at the new positions, then the observation refilled | the same, inside sensing |
| lossy links | :class:`swarm_env.faults.MessageBuffer` (following each source from slot to slot on a dynamic topology) | same |
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from swarm_env import faults, rewards
from swarm_env.config import WorldConfig, check_seed, first_bad_point, is_int
from swarm_env.faults import MessageBuffer
from swarm_env.fields import BumpField
from swarm_env.kernels import (
    FLAG,
    PARAM,
    SCALAR,
    VECTOR,
    all_finite,
    clock,
    euler_step,
    fill_observation,
    fused_world_step,
    received,
    relative_error,
    sensor_noise,
    step_params,
    terminate,
)
from swarm_env.observations import BLOCKS, block_offsets, build_observation, layout_size
from swarm_env.puffs import PuffField
from swarm_env.targets import LevelSetTarget, TargetSample
from swarm_env.topology import proximity


def fused_schedule(field: object, target: object) -> str | None:
    """The fused schedule (:data:`swarm_env.kernels.SCHEDULES`) a field and a target can take:
    ``"circle"`` for a bump field with a circle or sphere target, ``"puffs"`` for the 2D carried
    puffs with a level-set target, None (the staged path) for any other pair. A subclass that
    overrides what the puffs schedule computes (the field's ``evaluate`` or ``level_set``, the
    target's ``evaluate``) goes stage by stage, so that its override runs."""
    if isinstance(field, BumpField) and getattr(target, "fused", False):
        return "circle"
    if (isinstance(field, PuffField) and isinstance(target, LevelSetTarget) and field.dim == 2
            and type(target).evaluate is LevelSetTarget.evaluate and type(field).evaluate is PuffField.evaluate
            and type(field).level_set is PuffField.level_set):
        return "puffs"
    return None


class InvalidActionError(ValueError):
    """An action array or dict that the world cannot execute; the state is left unchanged."""


@dataclass
class Sensing:
    """What the agents sense at the current positions (batched ``(E, N, ...)``)."""

    c: np.ndarray
    grad_c: np.ndarray
    sensed_c: np.ndarray
    sensed_grad_c: np.ndarray
    sample: TargetSample
    relative_error: np.ndarray
    link_idx: np.ndarray
    link_mask: np.ndarray
    prox_idx: np.ndarray
    prox_dist: np.ndarray
    prox_mask: np.ndarray
    observation: np.ndarray | None = None  # filled by the fused step; handed out once by observe()

    @property
    def target_tangent(self) -> np.ndarray:
        """``sample.tangent``: the boundary's tangent at the nearest points (the next step's
        progress reward is measured along it)."""
        return self.sample.tangent


@dataclass
class StepResult:
    """What one step did. ``rewards`` and every entry of ``terms`` are ``(E, N)``; ``terminated``
    marks agents removed this step (left the domain or ``failed``), ``truncated`` ``(E,)`` envs
    that reached ``max_cycles``."""

    rewards: np.ndarray
    terms: dict[str, np.ndarray]
    terminated: np.ndarray
    truncated: np.ndarray
    speed_clipped: np.ndarray
    failed: np.ndarray


class _Row:
    """An attribute that is row ``index`` of the output block ``block`` (``"flags"``,
    ``"scalars"`` or ``"vectors"``, :data:`swarm_env.kernels.STEP_BLOCKS`) of a fused step,
    sliced when first read. Most rows are not read every step, and slicing all of them would cost
    a tenth of a step at N = 25 (``benchmarks/README.md``)."""

    def __init__(self, block: str, index: int) -> None:
        self.block, self.index = block, index

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        row = obj.__dict__[self.name] = getattr(obj, self.block)[self.index]  # read once, then a plain attribute
        return row


class _FusedSample(TargetSample):
    """:class:`TargetSample` of a fused step (circle, sphere or level-set target: no curve parameter)."""

    parameter = None
    level, distance = _Row("scalars", SCALAR.level), _Row("scalars", SCALAR.distance)
    level_grad, nearest = _Row("vectors", VECTOR.level_grad), _Row("vectors", VECTOR.nearest)
    tangent = _Row("vectors", VECTOR.tangent)

    def __init__(self, scalars: np.ndarray, vectors: np.ndarray) -> None:
        self.scalars, self.vectors = scalars, vectors


class _FusedSensing(Sensing):
    """:class:`Sensing` of a fused step; ``sensed_*``, links, proximity and the observation are
    plain attributes."""

    c, relative_error = _Row("scalars", SCALAR.c), _Row("scalars", SCALAR.relative_error)
    grad_c = _Row("vectors", VECTOR.grad_c)
    target_tangent = property(lambda self: self.vectors[VECTOR.tangent])  # read by every step: not via sample

    def __init__(self, scalars: np.ndarray, vectors: np.ndarray) -> None:
        self.scalars, self.vectors = scalars, vectors

    @cached_property
    def sample(self) -> _FusedSample:
        return _FusedSample(self.scalars, self.vectors)


class _FusedStepResult(StepResult):
    """:class:`StepResult` of a fused step; ``rewards``, ``terminated`` and ``truncated`` are plain
    attributes, ``speed_clipped`` and ``failed`` rows unless given."""

    def __init__(self, flags: np.ndarray, scalars: np.ndarray, clipped: np.ndarray | None,
                 no_failures: np.ndarray | None) -> None:
        self.flags, self.scalars = flags, scalars
        self.rewards, self.terminated = scalars[SCALAR.total], flags[FLAG.outside]
        if clipped is not None:
            self.speed_clipped = clipped
        if no_failures is not None:
            self.failed = no_failures

    speed_clipped, failed = _Row("flags", FLAG.clipped), _Row("flags", FLAG.failed)

    @cached_property
    def terms(self) -> dict[str, np.ndarray]:
        return {name: self.scalars[getattr(SCALAR, name)] for name in ("error", "progress", "collision")}


class World:
    """``num_envs`` independent copies of one scenario, stepped together.

    For a bump field with a circle or sphere target (every paper scenario but the curve, faults
    included) and for the carried puffs with a level-set target (the gyre scenarios) a step is one
    compiled pass per env (:func:`swarm_env.kernels.fused_world_step`); other scenarios go stage
    by stage. Both are schedules of the same compiled stages and give the
    same numbers; ``world.fused = False`` forces the staged path. Arrays returned by ``step`` and held in
    ``sensing`` are new every step; ``observe()`` hands out the step's observation once and builds
    a fresh copy on later calls.

    Attributes:
        positions: ``(E, N, dim)`` agent positions in the world frame.
        alive: ``(E, N)`` agents still in the episode.
        t: ``(E,)`` simulated time; ``steps``: ``(E,)`` steps taken.
        layout: the observation layout (name -> slice).
    """

    def __init__(self, config: WorldConfig, num_envs: int = 1) -> None:
        if not isinstance(config, WorldConfig):
            raise TypeError(
                f"World needs a WorldConfig (build one with make_config(name, **overrides)), got {config!r}"
            )
        config.validate()
        if not (is_int(num_envs) and num_envs >= 1):
            raise ValueError(f"num_envs must be a positive int, got {num_envs!r}")
        self.config = config
        self.num_envs = int(num_envs)
        self.n_agents = config.n_agents
        self.dim = config.dim
        self.field = config.field.build(config, self.num_envs)
        self.target = config.target
        n_link = config.topology.n_links
        lossy = config.faults.lossy and n_link > 0
        self.layout = config.observation_layout()
        self.obs_size = layout_size(self.layout)
        self._offsets = block_offsets(self.layout)
        known = set(BLOCKS)
        self._observing_parts = [
            part for part in config.parts().values() if any(b not in known for b, _ in part.obs_blocks(config))
        ]
        shape = (self.num_envs, self.n_agents)
        self.positions = np.zeros(shape + (self.dim,))
        self.alive = np.zeros(shape, dtype=bool)
        self.t = np.zeros(self.num_envs)
        self.steps = np.zeros(self.num_envs, dtype=np.int64)
        self.velocity = np.zeros(shape + (self.dim,))  # actual velocity, kept for the actuator lag
        self.messages = MessageBuffer(shape + (n_link,), self.dim, config.message_loss) if lossy else None
        self._fresh = np.ones(self.num_envs, dtype=bool)
        self._no_failures = np.zeros(shape, dtype=bool)
        self._no_failures.flags.writeable = False
        self.rng = np.random.default_rng()
        self._links: tuple[np.ndarray, np.ndarray] | None = None
        self._params, self._params_for, self._params_changes = None, None, -1  # step_params(config), cached
        self.sensing: Sensing | None = None
        #: Take the fused step (one compiled pass per env) where the scenario allows it; set False
        #: to force the stage-by-stage path, which gives the same numbers (tests compare them).
        self.fused = True
        #: the fused schedule this world can take (:data:`swarm_env.kernels.SCHEDULES`), or None
        self._schedule = fused_schedule(self.field, self.target)
        self._fusable = self._schedule is not None
        self._dynamic = config.topology.dynamic  # links re-formed every step from what agents sense

    # ------------------------------------------------------------------ reset and step
    def seed(self, seed: int | None) -> None:
        """Reseed the world's generator (start jitter, random fields, faults)."""
        self.rng = np.random.default_rng(check_seed(seed))

    def reset(
        self, seed: int | None = None, envs: np.ndarray | None = None, positions: np.ndarray | None = None
    ) -> None:
        """Reset all envs, or only the indices (or boolean mask) ``envs``.

        ``positions`` ``(len(envs), N, dim)`` overrides the scenario's start. Bad arguments raise
        ``ValueError`` before anything changes.
        """
        idx = self._env_indices(envs)
        if positions is not None:
            positions = self._check_positions(positions, idx.size)
        if seed is not None:
            self.seed(seed)
        if idx.size == 0:
            return
        self.config.field.resample(self.field, self.rng, idx)
        start = self.config.start.positions(self.config, self.field, self.rng, idx)
        self.positions[idx] = start if positions is None else positions
        self.alive[idx] = True
        self.velocity[idx] = 0.0
        self._fresh[idx] = True
        self.t[idx] = 0.0
        self.steps[idx] = 0
        self._links = None
        self._sense()

    def _env_indices(self, envs: np.ndarray | None) -> np.ndarray:
        """``envs`` of :meth:`reset` as an index array: None (all), indices, or a boolean mask."""
        n = self.num_envs
        if envs is None:
            return np.arange(n)
        idx = np.asarray(envs)
        if idx.dtype == bool:
            if idx.shape != (n,):
                raise ValueError(f"envs as a boolean mask must have shape ({n},), one flag per env, got shape {idx.shape}")
            return np.flatnonzero(idx)
        if idx.size == 0:
            return idx
        if idx.dtype.kind not in "iu" or idx.ndim > 1:
            raise ValueError(f"envs must be None, env indices (ints) or a boolean mask of {n} flags, got {envs!r}")
        if idx.min() < 0 or idx.max() >= n:
            raise ValueError(f"envs must be indices of envs 0..{n - 1}, got {idx.tolist()}")
        return idx

    def _check_positions(self, positions: np.ndarray, count: int) -> np.ndarray:
        """``positions`` of :meth:`reset` for ``count`` envs: real, finite, inside ``domain_radius``."""
        expected = (count, self.n_agents, self.dim)
        try:
            arr = np.asarray(positions)
        except Exception as exc:  # ragged lists and the like
            raise ValueError(f"positions must be an array of shape {expected}: {exc}") from exc
        if arr.dtype.kind not in "fiu":
            raise ValueError(f"positions must be real numbers (a float array), got dtype {arr.dtype}")
        try:
            arr = np.broadcast_to(arr.astype(np.float64), expected)
        except ValueError:
            raise ValueError(f"positions must have shape {expected} (envs reset, agents, dim), got {arr.shape}") from None
        radius = self.config.domain_radius
        bad = first_bad_point(arr, radius)
        if bad is not None:
            (e, i), why = bad
            if why == "not finite":
                raise ValueError(f"positions must be finite; env {e}, agent {i} has {arr[e, i].tolist()} (NaN or inf)")
            raise ValueError(
                f"positions must lie within domain_radius ({radius!r}) of the origin; env {e}, agent {i} at "
                f"{arr[e, i].tolist()} would be terminated on the first step"
            )
        return arr

    def check_actions(self, actions: np.ndarray) -> np.ndarray:
        """Validate a velocity array ``(E, N, dim)`` and return it as float64.

        Raises :class:`InvalidActionError` naming the problem: wrong type, shape, dtype, or a
        non-finite entry (with the first offending env and agent).
        """
        expected = (self.num_envs, self.n_agents, self.dim)
        if type(actions) is np.ndarray and actions.dtype == np.float64 and actions.shape == expected:
            arr = actions  # the common case: nothing to convert
        else:
            try:
                arr = np.asarray(actions)
            except Exception as exc:  # ragged lists and the like
                raise InvalidActionError(f"actions must be an array of shape {expected}: {exc}") from exc
            if arr.shape != expected:
                raise InvalidActionError(f"actions must have shape {expected} (envs, agents, dim), got {arr.shape}")
            if arr.dtype.kind not in "fiu":
                raise InvalidActionError(f"actions must be real numbers (a float array), got dtype {arr.dtype}")
            arr = arr.astype(np.float64)
        if not all_finite(arr):
            bad = ~np.isfinite(arr).all(axis=-1) & self.alive
            if bad.any():
                e, i = np.argwhere(bad)[0]
                raise InvalidActionError(
                    f"actions must be finite; env {e}, agent {i} has {arr[e, i].tolist()} (NaN or inf)"
                )
        return arr

    def step(self, actions: np.ndarray) -> StepResult:
        """Advance every env by one forward-Euler step of the velocity commands ``actions``.

        Agents that leave the ball of ``domain_radius`` are terminated. Envs are not reset here:
        the adapters decide when (the vector env resets finished envs in the same call).
        """
        velocity = self.check_actions(actions)
        if self.sensing is None:
            raise RuntimeError("step() before reset(): call reset() first")
        cfg = self.config
        clipped_command = None
        if cfg.actuation_lag > 0:
            velocity, clipped_command = self._lag(velocity)
        if cfg is not self._params_for or cfg.changes != self._params_changes:  # fields may change between steps
            self._params, self._params_for, self._params_changes = step_params(cfg), cfg, cfg.changes
        params = self._params
        params[PARAM.offset] = self.field.offset
        fail, noise = faults.step_draws(self.rng, cfg, self.t, self.positions.shape)  # one order for both schedules
        if self.fused and self._fusable:
            return self._fused_step(velocity, clipped_command, params, fail, noise)
        # the staged schedule: each stage over all envs (swarm_env.kernels), the target in between
        old_tangent = self.sensing.target_tangent
        displacement, clipped, outside = euler_step(self.positions, velocity, self.alive, params)
        was_alive, failed, removed = terminate(self.alive, outside, fail)  # outside: now "left or failed"
        truncated = clock(self.t, self.steps, params)
        if removed:
            self._links = None
        self._sense(noise)
        s = self.sensing
        terms, total = rewards.reward_terms(params, displacement, old_tangent, s.relative_error, s.prox_dist, was_alive)
        return StepResult(
            rewards=total,
            terms=terms,
            terminated=outside,
            truncated=truncated,
            speed_clipped=clipped if clipped_command is None else clipped_command,
            failed=self._no_failures if fail is None else failed,
        )

    def _lag(self, velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The actuator lag (:func:`swarm_env.faults.lagged_velocity`): the actual velocity, kept
        in ``self.velocity``, and which commands were clipped."""
        cfg = self.config
        self.velocity, clipped = faults.lagged_velocity(
            self.velocity, velocity, self.alive, cfg.v_max, cfg.dt, cfg.actuation_lag
        )
        return self.velocity, clipped

    def _fused_step(self, velocity: np.ndarray, clipped_command: np.ndarray | None, params: np.ndarray,
                    fail: np.ndarray | None, noise: tuple[np.ndarray | None, np.ndarray | None]) -> StepResult:
        """The fused schedule of the step above (a bump field with a circle or sphere target, or the
        carried puffs with a level-set target): every stage per env in one compiled pass
        (:func:`swarm_env.kernels.fused_world_step`)."""
        cfg = self.config
        t_new = self.t + cfg.dt
        field = self.field
        if self._links is None:
            self._links = cfg.topology.links(self.alive)
        k = cfg.proximity_k
        target = self.target
        if self._schedule == "circle":
            sense = (field.centres_at(t_new), field.sigma, field.weights, target.centre_at(field, t_new))
            scale = target.radius_at(t_new)
        else:  # "puffs": the puffs advanced to the new time, and the level set's settings
            sense = (*field.puffs_at(t_new), np.array([target.c0, target.newton_steps, target.max_step], dtype=np.float64))
            scale = target.scale(t_new)
        removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs = (
            fused_world_step(
                self._schedule, self.positions, velocity, self.alive, self.t, self.steps, params, sense, scale,
                self.sensing.target_tangent, self._links[0], self._links[1], max(k, 1), k, self._offsets,
                self.obs_size, *noise, fail,
            )
        )  # the kernel advances self.t and self.steps too
        if k < prox_idx.shape[2]:  # k = 0: one slot searched for the collision term, none observed
            prox_idx, prox_mask = prox_idx[..., :k], prox_mask[..., :k]
        sensing = self.sensing = _FusedSensing(scalars, vectors)
        if removed or self._dynamic:  # links changed: agents left, or they are re-formed; refill
            if self._dynamic:
                self._links = cfg.topology.sensed_links(self.positions, self.alive, sensed_g)
            else:
                self._links = cfg.topology.links(self.alive)
            fill_observation(
                obs, self.positions, self.alive, sensed_c, sensed_g, sensing.sample.level, sensing.sample.level_grad,
                self._links[0], self._links[1], prox_idx, prox_mask, sensing.sample.nearest, sensing.sample.tangent,
                self._offsets,
            )
        sensing.sensed_c, sensing.sensed_grad_c = sensed_c, sensed_g
        sensing.link_idx, sensing.link_mask = self._links
        sensing.prox_idx, sensing.prox_dist, sensing.prox_mask = prox_idx, prox_dist, prox_mask
        if self.messages is not None:
            self._update_messages(sensed_c)
            obs = self._received(obs)
        sensing.observation = obs
        result = _FusedStepResult(flags, scalars, clipped_command, self._no_failures if fail is None else None)
        result.truncated = truncated
        return result

    # ------------------------------------------------------------------ sensing
    def _sense(self, noise: tuple[np.ndarray | None, np.ndarray | None] | None = None) -> None:
        """The sensing stages over all envs at the current positions, into ``self.sensing``:
        field, target (any kind), links, neighbours, sensor ``noise`` (drawn here if None), the
        relative error; then the lossy links."""
        cfg = self.config
        if noise is None:
            noise = faults.noise_draws(self.rng, self.positions.shape, cfg.noise_c, cfg.noise_grad)
        c, grad_c = self.field.evaluate(self.positions, self.t)
        sample = self.target.evaluate(self.field, self.positions, self.t)
        if self._links is None and not self._dynamic:
            self._links = cfg.topology.links(self.alive)
        # k >= 1 even without proximity observations: the collision term needs the nearest distance
        prox_idx, prox_dist, prox_mask = proximity(self.positions, self.alive, max(cfg.proximity_k, 1), cfg.sensing_radius)
        k = cfg.proximity_k
        sensed_c, sensed_grad = sensor_noise(c, grad_c, *noise)
        if self._dynamic:  # re-formed from what the agents sense here
            self._links = cfg.topology.sensed_links(self.positions, self.alive, sensed_grad)
        self.sensing = Sensing(
            c=c,
            grad_c=grad_c,
            sensed_c=sensed_c,
            sensed_grad_c=sensed_grad,
            sample=sample,
            relative_error=relative_error(sample.distance, self.target.scale(self.t)),
            link_idx=self._links[0],
            link_mask=self._links[1],
            prox_idx=prox_idx[..., :k],
            prox_dist=prox_dist,
            prox_mask=prox_mask[..., :k],
        )
        self._update_messages(sensed_c)

    def _update_messages(self, sensed_c: np.ndarray) -> None:
        """Lossy links (:class:`swarm_env.faults.MessageBuffer`): what each link delivers this
        step, after sensing (the buffer's draws come after the noise's)."""
        if self.messages is not None:
            if self._dynamic:  # each link's last message moves with its source to the slot it holds now
                self.messages.follow_sources(self._links[0], self._links[1])
            self.messages.update(self.rng, self.positions, self._links[0], self._links[1], sensed_c, self._fresh)
            self._fresh[:] = False

    def _received(self, obs: np.ndarray) -> np.ndarray:
        """With lossy links, the link blocks of ``obs`` hold the last received values and their age."""
        if self.messages is not None:
            m = self.messages
            received(obs, self.alive, m.rel, m.c, m.age, self._offsets)
        return obs

    def observe(self) -> np.ndarray:
        """Every agent's observation, ``(E, N, D)`` float32 (see :mod:`swarm_env.observations`)."""
        s = self.sensing
        if s is None:
            raise RuntimeError("observe() before reset(): call reset() first")
        if s.observation is not None:  # the fused step's, handed out once (the caller owns it)
            obs, s.observation = s.observation, None
            return self._part_blocks(obs)
        curve = "curve_offset" in self.layout
        obs = build_observation(
            self.layout,
            positions=self.positions,
            alive=self.alive,
            c=s.sensed_c,
            grad_c=s.sensed_grad_c,
            c0=s.sample.level,
            grad_c0=s.sample.level_grad,
            link_idx=s.link_idx,
            link_mask=s.link_mask,
            prox_idx=s.prox_idx,
            prox_mask=s.prox_mask,
            curve_nearest=s.sample.nearest if curve else None,
            curve_tangent=s.sample.tangent if curve else None,
            offsets=self._offsets,
            size=self.obs_size,
        )
        return self._part_blocks(self._received(obs))  # lost messages: the last received values, and their age

    def _part_blocks(self, obs: np.ndarray) -> np.ndarray:
        """The blocks that parts add beyond those the compiled fill knows
        (:meth:`swarm_env.parts.base.Part.observe`), zero for dead agents."""
        for part in self._observing_parts:
            for name, values in part.observe(self).items():
                obs[..., self.layout[name]] = np.where(self.alive[..., None], values, 0.0)
        return obs

    def env_field(self, e: int) -> BumpField:
        """A one-env view of the field of env ``e`` (for drawing and analysis)."""
        return self.field.env(e)

    # ------------------------------------------------------------------ global views
    @property
    def state_size(self) -> int:
        return self.n_agents * (self.dim + 1) + 1

    def state(self) -> np.ndarray:
        """Global state ``(E, N * (dim + 1) + 1)`` float32: positions (zero for dead agents),
        alive flags, and time; for centralised critics."""
        if self.sensing is None:
            raise RuntimeError("state() before reset(): call reset() first")
        pos = np.where(self.alive[..., None], self.positions, 0.0).reshape(self.num_envs, -1)
        return np.concatenate([pos, self.alive.astype(float), self.t[:, None]], axis=1).astype(np.float32)

    def metrics(self) -> dict[str, np.ndarray]:
        """:meth:`swarm_metrics` and the figures the target adds (the level set's per-component
        ones, :mod:`swarm_env.components`: several times the cost of a step to compute)."""
        return self.swarm_metrics() | self.target.metrics(self)

    def swarm_metrics(self) -> dict[str, np.ndarray]:
        """Swarm-level figures per env, each ``(E,)``.

        | key | meaning |
        | --- | --- |
        | ``mean_relative_error``, ``max_relative_error`` | over living agents |
        | ``coverage`` | fraction of ``N`` equal arcs of the boundary holding an agent within 5% of it |
        | ``min_pair_distance`` | smallest distance between two living agents |
        | ``collisions`` | living agents closer than ``min_distance`` to another |
        | ``alive`` | living agents |
        """
        s = self.sensing
        if s is None:
            raise RuntimeError("metrics() before reset(): call reset() first")
        coordinate = self.target.coordinate(self.field, s.sample, self.t)
        return rewards.metrics(self.positions, self.alive, s.relative_error, coordinate, s.prox_dist[..., 0],
                               self.config.min_distance)

    def snapshot(self) -> dict:
        """A deep copy of the mutable state (for rollback and for tests)."""
        return copy.deepcopy(
            {
                k: getattr(self, k)
                for k in ("positions", "alive", "t", "steps", "rng", "_links", "sensing", "field", "velocity", "messages", "_fresh")
            }
        )

    def restore(self, snap: dict) -> None:
        for key, value in copy.deepcopy(snap).items():
            setattr(self, key, value)
