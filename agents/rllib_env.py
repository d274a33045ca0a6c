"""# The RLlib multi-agent env (``swarm_env_boundary``)

| | |
| --- | --- |
| Import | ``from agents.rllib_env import BoundaryMultiAgentEnv, ENV_NAME`` (needs the ``rllib`` extra) |
| Registered as | ``"swarm_env_boundary"`` with ``ray.tune.registry.register_env`` (on import) |
| API | RLlib's ``MultiAgentEnv``, new API stack (``EnvRunner`` + ``MultiAgentEpisode``) |
| Agents | ``agent_0`` ... ``agent_{N-1}``, the ParallelEnv's ``possible_agents`` |
| Action space (per agent) | ``frame=None``: the ParallelEnv's ``Box(-v_max, v_max, (dim,))``; a frame: ``Box(-1, 1, (dim,))`` |
| Observation space (per agent) | ``frame=None``: the ParallelEnv's ``(D,)``; a frame: the ``(D',)`` of :func:`swarm_env.vector.frame_layout` |

## Description
A thin adapter from :func:`swarm_env.parallel_env` to ``ray.rllib.env.multi_agent_env.MultiAgentEnv``:
it sets ``agents``, ``possible_agents``, ``observation_spaces`` and ``action_spaces`` (one entry per
possible agent) explicitly, returns dicts from ``reset`` and ``step`` and adds RLlib's ``"__all__"``
key to ``terminateds`` and ``truncateds``. It holds no physics: every step is the ParallelEnv's.

## Frames
``frame=None`` passes observations and actions through unchanged. ``frame="world"`` or
``"gradient"`` applies exactly the encoding of the SB3 path (:mod:`swarm_env.vector`): the
observation in that frame and a normalised action ``a`` in ``[-1, 1]`` turned into the velocity
``action_scale * a`` (in the gradient frame, ``a`` is in the agent's own ``(n, t)`` frame of the
observation it acted on). :mod:`agents.rllib_train` trains with the SB3 path's frame and action
scale (:func:`agents.runs.default_env_kwargs`), so the two backends learn the same task.

## Agents removed mid-episode
An agent that leaves the domain, or fails (``failure_schedule``), is in the step's dicts once more
with its last observation (all zero: it senses nothing), its reward and ``terminateds[agent] =
True``; it then leaves ``agents`` and appears in no later dict, as ``MultiAgentEpisode`` requires.
``terminateds["__all__"]`` is True once every agent is gone; ``truncateds["__all__"]`` (and every
living agent's flag) is True at ``max_cycles``.

## ``env_config``
``{"scenario": "paper_2d_swarm", "overrides": {...WorldConfig fields...}, "frame": None,
"action_scale": 5.0}``; every key is optional, any other key is an error.

```python
from ray.rllib.algorithms.ppo import PPOConfig
import agents.rllib_env  # registers "swarm_env_boundary"

config = PPOConfig().environment("swarm_env_boundary", env_config={"scenario": "paper_2d_swarm",
                                 "overrides": {"n_agents": 5}, "frame": "gradient"})
```
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np
from ray.rllib.env.multi_agent_env import MultiAgentEnv
from ray.tune.registry import register_env

from swarm_env.boundary_v1 import parallel_env
from swarm_env.frames import DEFAULT_ACTION_SCALE, FRAMES, LOCAL_FRAMES, decode_action, encode_observation, frame_layout

ENV_NAME = "swarm_env_boundary"
ENV_CONFIG_KEYS = ("scenario", "overrides", "frame", "action_scale")


class BoundaryMultiAgentEnv(MultiAgentEnv):
    """RLlib ``MultiAgentEnv`` over the boundary-tracking ``ParallelEnv``; see the module docstring.

    Args:
        config: the ``env_config`` (RLlib passes an ``EnvContext``, a dict): ``scenario``,
            ``overrides`` (WorldConfig fields), ``frame`` (None, ``"world"`` or ``"gradient"``)
            and ``action_scale`` (the speed of an action component of 1, with a frame).
    """

    metadata = {"render_modes": [], "name": ENV_NAME}

    def __init__(self, config: Mapping[str, Any] | None = None) -> None:
        super().__init__()
        config = dict(config or {})
        unknown = sorted(set(config) - set(ENV_CONFIG_KEYS))
        if unknown:
            raise TypeError(f"unknown env_config key(s) {unknown}; valid keys: {list(ENV_CONFIG_KEYS)}")
        self.scenario: str = config.get("scenario", "paper_2d_swarm")
        self.frame: str | None = config.get("frame")
        if self.frame is not None and self.frame not in FRAMES:
            raise ValueError(f"frame must be None or one of {FRAMES}, got {self.frame!r}")
        scale = config.get("action_scale")
        self.action_scale = float(DEFAULT_ACTION_SCALE if scale is None else scale)
        self.env = parallel_env(self.scenario, **dict(config.get("overrides") or {}))
        world_config = self.env.config
        if self.frame in LOCAL_FRAMES and world_config.dim != 2:
            raise ValueError(f"frame='gradient' needs a 2D scenario; {self.scenario!r} is {world_config.dim}D")
        self.world_layout = self.env.obs_layout
        self.possible_agents = list(self.env.possible_agents)
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        if self.frame is None:
            self.obs_layout = dict(self.world_layout)
            obs_space = self.env.observation_space(self.possible_agents[0])
            act_space = self.env.action_space(self.possible_agents[0])
        else:
            self.obs_layout = frame_layout(self.world_layout, self.frame)
            size = max(s.stop for s in self.obs_layout.values())
            obs_space = gymnasium.spaces.Box(-np.inf, np.inf, (size,), np.float32)
            act_space = gymnasium.spaces.Box(-1.0, 1.0, (world_config.dim,), np.float32)
        self.observation_spaces = {a: obs_space for a in self.possible_agents}
        self.action_spaces = {a: act_space for a in self.possible_agents}
        # the (n, t) frame each agent observed last, to decode its next action (gradient frame)
        self._normals = np.zeros((world_config.n_agents, world_config.dim))

    # -------------------------------------------------------------------- views
    @property
    def config(self):
        """The :class:`~swarm_env.config.WorldConfig` of the wrapped env."""
        return self.env.config

    def metrics(self) -> dict[str, float]:
        """The swarm figures of :meth:`swarm_env.boundary_v1.raw_env.metrics`."""
        return self.env.metrics()

    # -------------------------------------------------------------------- encoding
    def _encode(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        if self.frame is None or not observations:
            return observations
        names = list(observations)
        stacked = np.stack([observations[a] for a in names])
        encoded, normal = encode_observation(stacked, self.world_layout, self.frame)
        if normal is not None:
            self._normals[[self._index[a] for a in names]] = normal
        return {a: encoded[i] for i, a in enumerate(names)}

    def _decode(self, action_dict: Mapping[str, Any]) -> dict[str, np.ndarray]:
        if self.frame is None or not action_dict:
            return dict(action_dict)
        names = list(action_dict)
        actions = np.stack([np.asarray(action_dict[a], dtype=np.float64) for a in names])
        normal = self._normals[[self._index[a] for a in names]] if self.frame in LOCAL_FRAMES else None
        velocity = decode_action(actions, normal, self.action_scale)
        return {a: velocity[i] for i, a in enumerate(names)}

    # -------------------------------------------------------------------- API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode; returns ``(observations, infos)``, one entry per agent."""
        observations, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.agents)
        return self._encode(observations), infos

    def step(self, action_dict: Mapping[str, Any]):
        """One step of every living agent; returns the five dicts, with ``"__all__"`` in the
        terminated and truncated ones (see the module docstring)."""
        observations, rewards, terminations, truncations, infos = self.env.step(self._decode(action_dict))
        self.agents = list(self.env.agents)
        truncated = any(truncations.values())
        terminateds = dict(terminations)
        truncateds = dict(truncations)
        terminateds["__all__"] = not self.agents and not truncated
        truncateds["__all__"] = truncated
        return self._encode(observations), rewards, terminateds, truncateds, infos

    def render(self):
        """Not supported on the RLlib path (render the ParallelEnv, ``self.env``, instead)."""
        return None

    def close(self) -> None:
        self.env.close()


def make_env(config: Mapping[str, Any] | None = None) -> BoundaryMultiAgentEnv:
    """The env creator registered under :data:`ENV_NAME`."""
    return BoundaryMultiAgentEnv(config)


def register(name: str = ENV_NAME) -> str:
    """Register the env with Ray Tune's registry under ``name`` (done on import) and return it."""
    register_env(name, make_env)
    return name


register()
