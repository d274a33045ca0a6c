"""A centralised single-agent view (``swarm_env/BoundaryCentral-v3``): one policy drives all agents.

| | |
| --- | --- |
| Observation | ``Box((N * D,), float32)``: every agent's observation stacked, agent 0 first; zeros for removed agents |
| Action | ``Box(-v_max, v_max, (N * dim,), float32)``: every agent's velocity stacked; ignored for removed agents |
| Reward | mean of the living agents' rewards |
| Terminated | when no agent is left in the domain |
| Truncated | after ``max_cycles`` steps |
| Info | ``metrics()`` of the swarm, plus ``relative_error`` per agent ``(N,)`` |

Usable by any Gymnasium library; ``gymnasium.make("swarm_env/BoundaryCentral-v3", scenario=...)``.
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np

from swarm_env.boundary_v1 import _holds_bool, _start_option
from swarm_env.render import RenderingMixin
from swarm_env.scenarios import make_config
from swarm_env.world import InvalidActionError, World


class CentralEnv(RenderingMixin, gymnasium.Env):
    """Every agent of one world stacked into one Gymnasium agent (see the module docstring)."""

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(self, scenario: str = "paper_2d_swarm", render_mode: str | None = None, **overrides: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.config = make_config(scenario, **overrides)
        self.world = World(self.config, num_envs=1)
        self.render_mode = render_mode
        n, d, dim = self.config.n_agents, self.world.obs_size, self.config.dim
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (n * d,), np.float32)
        v = float(self.config.v_max)
        self.action_space = gymnasium.spaces.Box(-v, v, (n * dim,), np.float32)
        self._renderer = None
        self._over = True

    @property
    def obs_layout(self) -> dict[str, slice]:
        """Layout of one agent's block of the stacked observation."""
        return dict(self.world.layout)

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {k: float(v[0]) for k, v in self.world.metrics().items()}
        info["relative_error"] = self.world.sensing.relative_error[0].copy()
        return info

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        start = _start_option(options, self.config)  # checked first: a bad option changes nothing
        super().reset(seed=seed)
        # the world keeps its own generator; gymnasium's seeding reseeds it
        self.world.reset(
            seed=None if seed is None else int(self.np_random.integers(2**63 - 1)),
            positions=None if start is None else start[None],
        )
        self._over = False
        return self.world.observe()[0].reshape(-1), self._info()

    def step(self, action):
        if self._over:
            raise ValueError("the episode is over (terminated or truncated): call reset() before step()")
        a = np.asarray(action)
        n, dim = self.config.n_agents, self.config.dim
        if a.dtype != bool and _holds_bool(action):  # numpy would turn the bools into numbers
            raise InvalidActionError(f"action must be real numbers, not bools, got {action!r}")
        if a.shape != (n * dim,):
            raise ValueError(f"action must have shape ({n * dim},) (agents * dim), got {a.shape}")
        result = self.world.step(a.reshape(1, n, dim))
        alive_before = self.world.alive[0] | result.terminated[0]
        reward = float(result.rewards[0][alive_before].mean()) if alive_before.any() else 0.0
        terminated = not bool(self.world.alive[0].any())
        truncated = bool(result.truncated[0])
        self._over = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return self.world.observe()[0].reshape(-1), reward, terminated, truncated, self._info()
