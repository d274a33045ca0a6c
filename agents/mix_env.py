"""The vec env of a training mixture: :class:`MixVecEnv`, fixed-size world slots redrawn at
every reset by a strategy (:class:`agents.world_mix.WorldMixVecEnv` draws worlds, sizes and
faults; :class:`agents.fault_mix.FaultMixVecEnv` faults of one scenario)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from swarm_env.vector import LIVE_FIELDS, BoundaryVecEnv


class MixVecEnv(VecEnv):
    """SB3 ``VecEnv`` over one-env :class:`~swarm_env.vector.BoundaryVecEnv` worlds of fixed sizes
    whose settings are redrawn at every reset by :meth:`draw` (the strategy a subclass gives).

    The slots of world ``m`` follow those of world ``m - 1``; the autoreset contract is
    :class:`~swarm_env.vector.BoundaryVecEnv`'s (the last observation of an episode is its
    ``terminal_observation``; the returned one is the first of the next, drawn, world).
    ``kinds_now[m]`` names what world ``m`` runs now."""

    def __init__(self, sizes: Sequence[int], *, seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
                 overrides: Mapping[str, Any] | None = None, salt: int = 7919) -> None:
        self.env_kwargs, self.overrides = dict(env_kwargs or {}), dict(overrides or {})
        self.sizes = tuple(int(n) for n in sizes)
        self._salt = salt
        self.rng = np.random.default_rng([seed, salt])
        self.kinds_now: list[str] = [""] * len(self.sizes)
        self.worlds = [self._new_world(0)[0]]
        first = self.worlds[0]
        self.obs_layout = first.obs_layout
        self.worlds += [self._new_world(m)[0] for m in range(1, len(self.sizes))]
        self.frame, self.action_scale = first.frame, first.action_scale
        self._bounds = np.concatenate([[0], np.cumsum(self.sizes)])
        super().__init__(int(self._bounds[-1]), first.observation_space, first.action_space)

    def draw(self, m: int) -> tuple[str, dict[str, Any], str]:
        """The scenario, its overrides and a label for world ``m``'s next episode."""
        raise NotImplementedError

    def _new_world(self, m: int) -> tuple[BoundaryVecEnv, np.ndarray]:
        scenario, overrides, label = self.draw(m)
        self.kinds_now[m] = label
        env = BoundaryVecEnv(scenario, num_envs=1, **self.env_kwargs, **{**self.overrides, **overrides})
        if env.n_agents != self.sizes[m]:
            raise ValueError(f"world {label!r} of slot {m} has {env.n_agents} agents, the slot {self.sizes[m]}")
        if hasattr(self, "obs_layout") and env.obs_layout != self.obs_layout:
            raise ValueError(f"world {label!r} ({scenario}) has observation layout {sorted(env.obs_layout)}, "
                             f"the mixture's first world {sorted(self.obs_layout)}: one policy takes one layout")
        env.seed(int(self.rng.integers(2**31)))
        return env, env.reset()

    def reset(self) -> np.ndarray:
        obs = []
        for m in range(len(self.worlds)):
            self.worlds[m], first = self._new_world(m)
            obs.append(first)
        return np.concatenate(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        actions = np.asarray(self._actions)
        out_obs, out_rew, out_done, out_info = [], [], [], []
        for m, env in enumerate(self.worlds):
            obs, rew, done, info = env.step(actions[self._bounds[m]:self._bounds[m + 1]])
            if env.episode_metrics:  # its episode ended (and it reset): the next one is drawn anew
                env.episode_metrics = {}
                self.worlds[m], obs = self._new_world(m)
            out_obs.append(obs)
            out_rew.append(rew)
            out_done.append(done)
            out_info.extend(info)
        return np.concatenate(out_obs), np.concatenate(out_rew), np.concatenate(out_done), out_info

    # ------------------------------------------------------------------ the rest of VecEnv
    def close(self) -> None:
        for env in self.worlds:
            env.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self, attr_name) if hasattr(self, attr_name) else getattr(self.worlds[0], attr_name)
        return [value] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        for env in self.worlds:
            env.set_attr(attr_name, value)
        if attr_name in LIVE_FIELDS:  # and in every world drawn later
            self.overrides[attr_name] = value

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        result = getattr(self.worlds[0], method_name)(*method_args, **method_kwargs)
        return [result] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(self._get_indices(indices))

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        if seed is not None:
            self.rng = np.random.default_rng([seed, self._salt])
        return [seed] * self.num_envs
