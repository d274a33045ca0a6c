"""# The SB3 vector env (``swarm_env.vector_env``)

| | |
| --- | --- |
| Import | ``swarm_env.vector_env("paper_2d_swarm", num_envs=8)`` or ``BoundaryVecEnv(...)`` |
| Slots | ``num_envs = E * N``: slot ``i`` is agent ``i % N`` of env ``i // N`` |
| Action shape | ``(E * N, dim)``, float32 in ``[-1, 1]``, scaled to a speed (below) |
| Observation shape | ``(E * N, D)``, float32; ``obs_layout`` names the slices |
| Policy | one, shared by every agent of every env (parameter sharing) |

Every (env, agent) pair of a batched :class:`~swarm_env.world.World` is one slot of a
Stable-Baselines3 :class:`~stable_baselines3.common.vec_env.VecEnv`, so PPO or SAC train one
policy that every agent runs on its own observation. The world steps all envs at once; this
adapter only reshapes arrays, scales actions and writes the per-slot info dicts.

## Action space
``Box(-1, 1, (dim,))``. A Gaussian policy (PPO, SAC) works best with actions of order one, so the
action is a normalised velocity: ``v = action_scale * clip(a, -1, 1)`` (default
``action_scale = 5``, 2.5 times the snake's speed along the boundary; :mod:`agents.train` uses 8
for a faster approach; the world still clips ``|v|`` to ``v_max``). In the ``"gradient"`` frame (below) ``a`` is expressed in the agent's
local frame ``(n, t)`` and ``v = action_scale * (a_0 n + a_1 t)``. With ``action_power = p > 1``
each component is curved first, ``a_i -> sign(a_i) abs(a_i) ** p``
(:func:`swarm_env.frames.decode_action`): the bound is the same, small speeds take larger actions,
and a Gaussian policy's noise moves a hovering agent far less.

## Observation frames
``frame="world"`` (default): the world's observation unchanged (see
:mod:`swarm_env.observations`), ``obs_layout == world.layout``.

``frame="gradient"`` (2D only): every vector is expressed in the agent's own frame
``n = grad(C - C0) / |grad(C - C0)|``, ``t = perp(n) = (-n_y, n_x)``. On a boundary ``C = C0``
``n`` is its normal and ``t`` its tangent, and ``t`` is the direction the reward's ``progress``
term pays for (the paper's direction of travel), so "stay on the boundary and travel along it" is
nearly a constant action ``(-k (C - C0), +speed)`` whatever the agent's place on the boundary: a
64x64 MLP learns it in minutes, whereas in the world frame it must learn a rotation for every
heading. The frame is built from the agent's own sensing only (no absolute position).

| name | size | meaning |
| --- | --- | --- |
| ``C`` | 1 | concentration |
| ``C_minus_C0`` | 1 | ``C - C0`` (zero on the boundary) |
| ``grad_norm`` | 1 | ``abs(grad(C - C0))`` |
| ``distance_estimate`` | 1 | ``(C - C0) / abs(grad(C - C0))`` clipped to ``[-2, 2]``: a Newton estimate of the signed distance along ``n`` |
| ``distance_log`` | 1 | (``frame="gradient_log"`` only) ``sign(d) log(1 + abs(d) / 0.001)`` of that estimate ``d``: the same information, resolved as finely at 0.0001 as at 1 |
| ``grad_C``, ``grad_C0`` | 2, 2 | in ``(n, t)`` components (no ``grad_C0`` with ``observe="paper"``) |
| ``flow_velocity`` | 2 | (a carried field with ``observe_flow=True`` only) the flow where the agent is, in ``(n, t)`` |
| ``link_rel`` | 2 L | linked agents' relative positions in ``(n, t)`` |
| ``link_dC`` | L | their ``C`` minus this agent's (masked) |
| ``link_mask`` | L | 1 where the link is live |
| ``proximity_rel``, ``proximity_mask`` | 2 k, k | the proximity slots, relative positions in ``(n, t)`` |

Where ``grad(C - C0)`` vanishes (far from every bump) ``n`` falls back to the x axis. On the
paper's information set (``observe="paper"``, no ``grad_C0``) the frame is built from ``grad C``
alone, and ``abs(grad C)`` stands for ``abs(grad(C - C0))``: what the paper's agents can compute.

``frame="gradient_log"`` is the gradient frame with one more block, ``distance_log``. A policy
normalised by running statistics sees the distance estimate in units of its spread over training,
mostly the approach (order 1), so holding the boundary to 0.01% of its radius means acting on
inputs of order 1e-4: the log block gives the same precision an order-one input.

``frame="world_padded"`` and ``frame="local_padded"`` (3D only) give every 3D scenario one
layout, so one policy reads the sphere grid and the curve (:mod:`agents.world_mix`): the union
of their blocks at fixed places (:data:`swarm_env.frames.PADDED_3D`: 12 link slots, the curve's
``curve_offset`` and ``curve_tangent``), zero (and masked) where a world has no such block.
``world_padded`` keeps the world's axes; ``local_padded`` turns every vector into the agent's
axes ``(n, t1, t2)`` (:func:`swarm_env.frames.local_basis_3d`: ``n`` along ``grad(C - C0)``),
adds the scalar blocks of ``gradient_log`` and the links' ``C`` relative to the agent's
(``link_dC``), and decodes an action as ``v = action_scale * (a_0 n + a_1 t1 + a_2 t2)``.

The gradient frame has no ``link_age`` block: with message loss the agents see the last values
received, without their age, so the layout is the same with and without faults and a policy
trained on ``paper_2d_swarm`` runs unchanged on the fault scenarios (as in ``docs/rl/faults``).
Use the world frame to observe the age.

## Episode end and autoreset (SB3's contract)
An env's episode ends when it reaches ``max_cycles`` (truncation) or when all its agents have
been removed. It is reset inside the same ``step_wait``: the returned observation of its slots is
the first of the next episode, and each of its slots has ``dones[i] = True``,
``infos[i]["terminal_observation"]`` (the last observation) and
``infos[i]["TimeLimit.truncated"]`` (True for a time-out of a living agent, so PPO and SAC
bootstrap from the terminal observation's value; False otherwise).

## Removed agents: masked slots
An agent that leaves the ball of ``domain_radius`` is removed from its env, which goes on. Its slot
keeps a fixed place in the batch:

- in the step it leaves: ``dones[i] = True``, its reward of that step, ``TimeLimit.truncated``
  False (a true termination: GAE does not bootstrap past it), ``terminal_observation`` the zero
  vector (a removed agent senses nothing; the value is never bootstrapped from);
- afterwards, until its env ends: zero observation, zero reward, ``dones[i] = False`` and
  ``infos[i]["masked"] = True``. These "phantom" steps form one episode of zero reward that ends,
  not truncated, with its env, so GAE gives them advantage ``-V(0)`` and value target exactly 0,
  and nothing leaks into the real episodes before or after (the agent's own episode ended with
  ``done``; the next one starts after the phantom's ``done``). ``slot_mask`` (``(E * N,)``
  bool, True for living agents) says the same as an array.

Under ``VecMonitor`` each phantom counts as one extra episode of return 0 when its env ends
(flagged ``masked`` in its info).

A slot with nothing to report in a step (the common case) gets the shared, read-only empty dict
``EMPTY_INFO`` (see :class:`EmptyInfo`): reading it works as usual, writing to it raises, so a
wrapper that annotates every slot copies it first (SB3's ``VecMonitor`` only writes into copies).

After a step in which envs ended, ``episode_metrics`` holds their :meth:`World.metrics` just
before the reset (each ``(k,)``, with ``env_index``); :meth:`metrics` is the world's now.

``sensed`` is the world observation ``(E, N, D)`` (:mod:`swarm_env.observations`, world axes)
that the last returned observation encodes: what a scripted law or the shield reads for the same
state (a teacher's, :mod:`agents.imitation`). After an autoreset it is the next episode's first.
``normal`` is the frame that encoding used, which the next step decodes the actions in (None in
the world frames; see :func:`swarm_env.frames.encode_observation`).

## Seeding
The world has one generator for all envs. ``seed(s)`` stores ``s`` and the next ``reset()``
reseeds the world with it (SB3 semantics: seeds apply at the next reset); ``reset()`` without
a pending seed continues the generator. The same seed gives the same observations and, under
the same actions, the same episodes.

## Attributes through ``get_attr``, ``set_attr``, ``env_method``
All slots share one world, so an attribute or method is the vec env's own: ``get_attr(name)``
returns it once per requested slot, except ``env_index``, ``agent_index`` and ``alive``, which
are per slot. ``set_attr`` of a shared attribute needs all slots (``indices=None``); setting a
reward or start field of :class:`~swarm_env.config.WorldConfig` (``w_error``, ``w_progress``,
``start_jitter``, ...) changes the world's config (rewards from the next step, starts from the
next reset). ``env_method(name)`` calls the method once and repeats the result per slot.
``env_is_wrapped`` is False for every slot (no gymnasium wrappers inside).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn, tile_images

from swarm_env.config import WorldConfig, check_seed
from swarm_env.frames import (  # noqa: F401 (re-exported: the frames were defined here first)
    DEFAULT_ACTION_SCALE,
    DISTANCE_LOG_SCALE,
    FRAMES,
    LOCAL_FRAMES,
    ScalarHistory,
    check_action_power,
    decode_action,
    encode_observation,
    frame_layout,
    gradient_frame,
)
from swarm_env.kernels import all_finite
from swarm_env.scenarios import make_config
from swarm_env.shield import check_margin, shield_velocities
from swarm_env.world import InvalidActionError, World

# config fields that may change while the world runs (rewards now, starts at the next reset)
LIVE_FIELDS = frozenset(
    {
        "w_error",
        "w_progress",
        "w_collision",
        "progress_speed",
        "progress_band",
        "min_distance",
        "error_scale",
        "separation_distance",
        "separation_weight",
        "alive_bonus",
        "progress_peak",
        "start_jitter",
        "start_radius",
        "start_angle",
    }
)
_PER_SLOT = ("env_index", "agent_index", "alive")


class EmptyInfo(dict):
    """The info of a slot with nothing to report in a step: one shared, read-only, empty dict.

    A step at ``E = 1024`` has 25,600 slots and almost all of them have nothing to say; building a
    fresh dict for each cost about a millisecond a step (20% of it) and fed the garbage
    collector. Reading works as on any empty dict (``get``, ``in``, iteration, ``copy()`` gives a
    plain dict); writing raises, because the same object serves every such slot.
    """

    __slots__ = ()

    def _read_only(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError(
            "this slot's info is BoundaryVecEnv's shared empty info and is read-only; "
            "copy it first (info = dict(info)) to add keys"
        )

    __setitem__ = __delitem__ = __ior__ = setdefault = update = pop = popitem = clear = _read_only


EMPTY_INFO = EmptyInfo()


# ---------------------------------------------------------------------------- the critic's state
def critic_state_size(n_agents: int, dim: int) -> int:
    """The width of :func:`critic_state_block` for ``n_agents`` agents in ``dim`` dimensions:
    ``dim + 1 + n_agents * (dim + 1)``."""
    return dim + 1 + n_agents * (dim + 1)


def critic_state_block(world: World) -> np.ndarray:
    """``(E, N, dim + 1 + N (dim + 1))`` float32: for each agent, its own position, the episode's
    time over its length, then :meth:`World.state`'s positions and alive flags of every agent;
    zero for dead agents. What a centralised critic (MAPPO) reads; a decentralised actor must not
    (the world frame and other agents' absolute places are not what a vehicle senses)."""
    e, n, dim = world.positions.shape
    alive = world.alive[..., None]
    pos = np.where(alive, world.positions, 0.0)
    others = np.concatenate([pos, alive], axis=-1).reshape(e, 1, n * (dim + 1))
    time = (world.t / (world.config.max_cycles * world.config.dt))[:, None, None]
    block = np.concatenate([pos, np.broadcast_to(time, (e, n, 1)), np.broadcast_to(others, (e, n, n * (dim + 1)))],
                           axis=-1)
    return (block * alive).astype(np.float32)


# ---------------------------------------------------------------------------- the VecEnv
class BoundaryVecEnv(VecEnv):
    """SB3 ``VecEnv`` over a batched world, one slot per (env, agent); see the module docstring.

    Args:
        scenario: a scenario name (``swarm_env.list_scenarios()``) or a ready ``WorldConfig``.
        num_envs: ``E``, the number of independent worlds (the VecEnv has ``E * N`` slots).
        frame: ``"world"``, ``"gradient"`` or ``"gradient_log"`` (2D only), the observation and action frame.
        critic_state: append the block ``critic_state`` (:func:`critic_state_block`) for a
            centralised critic; a policy's actor must ignore it.
        history: append the block ``history`` (:class:`swarm_env.frames.ScalarHistory`): the
            frame's distance blocks at each of the ``history`` previous steps (local frames only).
        action_scale: the speed of an action component of 1.
        action_power: the curve of each action component, ``sign(a) abs(a) ** action_power``
            (1, the default: linear; see the module's action space).
        shield: None (default), or the margin of the separation shield (:mod:`swarm_env.shield`,
            ``keep = shield * min_distance``) applied to every decoded command before the world
            steps, so that a policy is trained behind the shield it will be evaluated with. The
            shield reads the world's proximity blocks; a policy does not see it act.
        render_mode: None or ``"rgb_array"``.
        **overrides: fields of :class:`~swarm_env.config.WorldConfig`.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        scenario: str | WorldConfig = "paper_2d_swarm",
        num_envs: int = 8,
        *,
        frame: str = "world",
        action_scale: float = DEFAULT_ACTION_SCALE,
        action_power: float = 1.0,
        critic_state: bool = False,
        history: int = 0,
        shield: float | None = None,
        render_mode: str | None = None,
        **overrides: Any,
    ) -> None:
        if frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
        if not (np.isfinite(action_scale) and action_scale > 0):
            raise ValueError(f"action_scale must be a positive number, got {action_scale!r}")
        power = check_action_power(action_power)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = make_config(scenario, **overrides)
        if frame in LOCAL_FRAMES and self.config.dim != 2:
            raise ValueError(f"frame {frame!r} needs a 2D scenario, {self.config.name!r} has dim={self.config.dim}")
        self.world = World(self.config, num_envs=num_envs)
        self.shield = None if shield is None else check_margin(shield)
        if self.shield is not None and "proximity_rel" not in self.world.layout:
            raise ValueError(f"shield needs the proximity blocks, which scenario {self.config.name!r} does not observe")
        self.frame = frame
        self.action_scale = float(action_scale)
        self.action_power = power
        self.n_envs = self.world.num_envs
        self.n_agents = self.world.n_agents
        self.obs_layout = frame_layout(self.world.layout, frame)
        obs_size = max(s.stop for s in self.obs_layout.values())
        self.history = None
        if history:
            if frame not in LOCAL_FRAMES:
                raise ValueError(f"history needs a local frame ({LOCAL_FRAMES}), got frame {frame!r}")
            self.history = ScalarHistory(self.obs_layout, history)
            self.obs_layout["history"] = slice(obs_size, obs_size + self.history.size)
            obs_size = self.obs_layout["history"].stop
        self.critic_state = bool(critic_state)
        if self.critic_state:
            self.obs_layout["critic_state"] = slice(obs_size, obs_size + critic_state_size(self.n_agents, self.config.dim))
            obs_size = self.obs_layout["critic_state"].stop
        observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (obs_size,), np.float32)
        action_space = gymnasium.spaces.Box(-1.0, 1.0, (self.config.dim,), np.float32)
        self.render_mode = render_mode
        super().__init__(self.n_envs * self.n_agents, observation_space, action_space)
        self.metadata = {"render_modes": ["rgb_array"]}
        self._pending_seed: int | None = None
        self._actions: np.ndarray | None = None
        self.normal: np.ndarray | None = None
        self.env_index = np.repeat(np.arange(self.n_envs), self.n_agents)
        self.agent_index = np.tile(np.arange(self.n_agents), self.n_envs)
        self.episode_metrics: dict[str, np.ndarray] = {}

    # ------------------------------------------------------------------ views
    @property
    def slot_mask(self) -> np.ndarray:
        """``(E * N,)`` True for slots whose agent is alive."""
        return self.world.alive.reshape(-1).copy()

    @property
    def alive(self) -> np.ndarray:
        return self.slot_mask

    def metrics(self) -> dict[str, np.ndarray]:
        """The world's swarm metrics now, each ``(E,)`` (see :meth:`World.metrics`)."""
        return self.world.metrics()

    def _observe(self, restart: np.ndarray | None = None, push: bool = True) -> np.ndarray:
        raw = self.world.observe()
        self.sensed = raw.copy()  # the world observation the returned one encodes (the shield reads it)
        obs, self.normal = encode_observation(raw, self.world.layout, self.frame, self.world.alive)
        if self.history is not None:
            obs = np.concatenate([obs, self.history.block(obs, self.world.alive, restart, push)], axis=-1)
        if self.critic_state:
            obs = np.concatenate([obs, critic_state_block(self.world)], axis=-1)
        return obs.reshape(self.num_envs, -1)

    # ------------------------------------------------------------------ seeding and reset
    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        """Store ``seed`` for the next ``reset()`` (one generator drives all envs); returns it
        once per slot. ``None`` draws a fresh seed, as SB3's base class does."""
        if seed is None:
            seed = int(np.random.randint(0, np.iinfo(np.uint32).max, dtype=np.uint32))
        self._pending_seed = check_seed(seed, optional=False)
        return [self._pending_seed] * self.num_envs

    def reset(self) -> np.ndarray:
        if any(self._options):
            raise ValueError(f"BoundaryVecEnv.reset() takes no options, got {self._options[0]}")
        self.world.reset(seed=self._pending_seed)
        self._pending_seed = None
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self._observe(restart=np.ones(self.n_envs, dtype=bool), push=False)

    # ------------------------------------------------------------------ stepping
    def step_async(self, actions: np.ndarray) -> None:
        if actions is None:
            raise InvalidActionError(f"actions must be an array of shape ({self.num_envs}, {self.config.dim}) (slots, dim), got None")
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(): call step(actions)")
        e, n, dim = self.n_envs, self.n_agents, self.config.dim
        actions = np.asarray(self._actions)
        self._actions = None
        if actions.shape != (e * n, dim):
            raise InvalidActionError(f"actions must have shape ({e * n}, {dim}) (slots, dim), got {actions.shape}")
        if actions.dtype.kind not in "fiu":
            raise InvalidActionError(f"actions must be real numbers (a float array), got dtype {actions.dtype}")
        normal = self.normal
        velocity = decode_action(actions.reshape(e, n, dim), normal, self.action_scale, self.action_power)
        if not all_finite(velocity):  # NaN and inf are not clipped: name the first living slot
            bad = ~np.isfinite(actions).all(axis=-1) & self.world.alive.reshape(-1)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                raise InvalidActionError(
                    f"actions must be finite; slot {i} (env {i // n}, agent {i % n}) has {actions[i].tolist()}"
                )
        if self.shield is not None:
            keep = self.shield * self.config.min_distance
            velocity = shield_velocities(velocity, self.sensed, self.world.layout, keep, self.config.dt)
        was_alive = self.world.alive.copy()
        result = self.world.step(velocity)
        obs = self._observe()
        rewards = result.rewards.astype(np.float32).reshape(-1)
        terminated = result.terminated.reshape(-1)
        anyone_left = terminated.any()
        # an env ends at max_cycles or when its last agent goes (envs start every step with agents)
        env_done = result.truncated | ~self.world.alive.any(axis=1) if anyone_left else result.truncated
        any_ended = bool(env_done.any())
        ended = np.repeat(env_done, n) if any_ended else None
        dones = terminated | ended if any_ended else terminated.copy()
        # slots with nothing to report share EMPTY_INFO; the others get a dict of their own
        infos: list[dict[str, Any]] = [EMPTY_INFO] * self.num_envs
        # phantom slots (removed in an earlier step): masked, zero reward
        if not was_alive.all():
            for i in np.flatnonzero(~was_alive.reshape(-1)):
                infos[i] = {"masked": True}
        if anyone_left:
            for i in np.flatnonzero(terminated):
                infos[i] = {"terminal_observation": obs[i].copy(), "TimeLimit.truncated": False}
        if any_ended:
            alive_now = self.world.alive.reshape(-1)
            timeout = np.repeat(result.truncated, n) & alive_now
            for i in np.flatnonzero(ended & ~terminated):
                info = infos[i] if infos[i] is not EMPTY_INFO else {}
                info["terminal_observation"] = obs[i].copy()
                info["TimeLimit.truncated"] = bool(timeout[i])
                infos[i] = info
            done_envs = np.flatnonzero(env_done)
            final = self.world.metrics()
            self.episode_metrics = {k: v[done_envs] for k, v in final.items()}
            self.episode_metrics["env_index"] = done_envs
            self.world.reset(envs=done_envs)
            obs = self._observe(restart=env_done, push=False)
        return obs, rewards, dones, infos

    # ------------------------------------------------------------------ attributes
    def _indices(self, indices: VecEnvIndices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, (int, np.integer)):
            return [int(indices)]
        return [int(i) for i in indices]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = self._indices(indices)
        if attr_name in _PER_SLOT:
            values = getattr(self, attr_name)
            return [values[i].item() for i in idx]
        value = getattr(self, attr_name)  # AttributeError for has_attr
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        idx = self._indices(indices)
        if attr_name in _PER_SLOT:
            raise AttributeError(f"{attr_name!r} is read-only (it follows from the world)")
        if attr_name == "shield":
            raise AttributeError("'shield' is fixed when the env is built: BoundaryVecEnv(..., shield=margin)")
        if sorted(idx) != list(range(self.num_envs)):
            raise ValueError(
                f"all {self.num_envs} slots share one world: set_attr({attr_name!r}) needs indices=None (all slots)"
            )
        if attr_name in LIVE_FIELDS:
            setattr(self.config, attr_name, value)  # validated first: a bad value changes nothing
            return
        if hasattr(self.config, attr_name):
            raise AttributeError(
                f"{attr_name!r} cannot change while the world runs; live fields: {', '.join(sorted(LIVE_FIELDS))}"
            )
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        idx = self._indices(indices)
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type[gymnasium.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    # ------------------------------------------------------------------ rendering
    def get_images(self) -> Sequence[np.ndarray | None]:
        """One ``rgb_array`` frame per env (not per slot)."""
        from swarm_env.render import Renderer

        return [Renderer(self.world, env_index=e).render("rgb_array") for e in range(self.n_envs)]

    def render(self, mode: str | None = None) -> np.ndarray | None:
        """The frames of all envs tiled in one ``rgb_array`` image."""
        mode = mode or self.render_mode
        if mode != "rgb_array":
            raise ValueError(f"BoundaryVecEnv renders 'rgb_array' only, got {mode!r}")
        return tile_images(self.get_images())

    def close(self) -> None:
        pass

    def __repr__(self) -> str:
        return (
            f"BoundaryVecEnv({self.config.name!r}, num_envs={self.n_envs}, agents={self.n_agents}, "
            f"slots={self.num_envs}, frame={self.frame!r})"
        )


def slot_indices(env_indices: Iterable[int], n_agents: int) -> np.ndarray:
    """The slots of the envs ``env_indices``."""
    e = np.asarray(list(env_indices), dtype=np.int64)
    return (e[:, None] * n_agents + np.arange(n_agents)[None, :]).reshape(-1)
