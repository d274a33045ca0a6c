"""Training with faults drawn at random per episode: :class:`FaultMixVecEnv`.

``swarm-env train --train-faults clean,noisy,failures,lossy,lag`` trains on ``num_envs`` worlds
of one env each; at every reset of a world (the first, and each end of episode) a fault kind is
drawn uniformly from the list and its intensity scaled by a factor drawn uniformly in
``[0.5, 1.5]``:

| kind | the next episode's faults |
| --- | --- |
| ``clean`` | none (the scenario itself) |
| ``noisy`` | ``noise_c`` and ``noise_grad`` of ``<scenario>_noisy``, times the factor |
| ``failures`` | ``failure_rate = 0.07 x factor`` per agent and second: about 20% of the agents fail in a 3 s training episode, at random times (the evaluation scenario ``<scenario>_failures`` fails 5 fixed agents at t = 3, after the end of a training episode) |
| ``lossy`` | ``message_loss`` of ``<scenario>_lossy``, times the factor (below 0.95) |
| ``lag`` | ``actuation_lag`` of ``<scenario>_lag``, times the factor |

Each world is a :class:`swarm_env.vector.BoundaryVecEnv` of one env; the slots of world ``m``
are ``m * N ... m * N + N - 1`` as in a single vec env of ``num_envs`` worlds, with the same
autoreset contract (the last observation of an episode is its ``terminal_observation``; the
returned one is the first of the next episode, under its new faults). The layouts must agree
(the local frames have no ``link_age`` block, so they do); the world frame with message loss does
not, and is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from swarm_env.scenarios import list_scenarios, make_config
from swarm_env.vector import LIVE_FIELDS, BoundaryVecEnv

FAULT_KINDS = ("clean", "noisy", "failures", "lossy", "lag")
FAILURE_RATE = 0.07
_FIELDS = {"noisy": ("noise_c", "noise_grad"), "lossy": ("message_loss",), "lag": ("actuation_lag",)}


def check_fault_kinds(scenario: str, kinds: Sequence[str]) -> None:
    """``ValueError`` naming what is wrong unless every kind is known and has its scenario."""
    if not kinds:
        raise ValueError(f"train_faults must name at least one of {FAULT_KINDS}")
    for kind in kinds:
        if kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault kind {kind!r} in train_faults; expected some of {FAULT_KINDS}")
        if kind in _FIELDS and f"{scenario}_{kind}" not in list_scenarios():
            raise ValueError(f"fault kind {kind!r} takes its settings from scenario {scenario}_{kind!s}, which does not exist")


def fault_overrides(scenario: str, kind: str, factor: float) -> dict[str, Any]:
    """The ``WorldConfig`` fields of one draw (the module table)."""
    if kind == "clean":
        return {}
    if kind == "failures":
        return {"failure_rate": FAILURE_RATE * factor}
    source = make_config(f"{scenario}_{kind}")
    out = {name: getattr(source, name) * factor for name in _FIELDS[kind]}
    if "message_loss" in out:
        out["message_loss"] = min(out["message_loss"], 0.95)
    return out


class FaultMixVecEnv(VecEnv):
    """``num_envs`` one-env worlds of ``scenario`` whose faults are redrawn at every reset (see
    the module docstring); ``env_kwargs`` and ``overrides`` are those of every
    :class:`~swarm_env.vector.BoundaryVecEnv`. ``kinds_now`` is the kind each world runs now."""

    def __init__(self, scenario: str, num_envs: int, kinds: Sequence[str], *, seed: int = 0,
                 env_kwargs: dict[str, Any] | None = None, overrides: dict[str, Any] | None = None) -> None:
        check_fault_kinds(scenario, kinds)
        self.scenario, self.kinds = scenario, tuple(kinds)
        self.env_kwargs, self.overrides = dict(env_kwargs or {}), dict(overrides or {})
        self.rng = np.random.default_rng([seed, 7919])
        self.kinds_now: list[str] = [""] * num_envs
        self.worlds = [self._draw(m)[0] for m in range(num_envs)]
        first = self.worlds[0]
        if first.frame == "world" and any(k == "lossy" for k in self.kinds):
            raise ValueError("message loss adds link_age to the world frame's layout: use a local frame with train_faults")
        self.n_agents = first.n_agents
        self.obs_layout = first.obs_layout
        self.frame, self.action_scale = first.frame, first.action_scale
        super().__init__(num_envs * self.n_agents, first.observation_space, first.action_space)

    def _draw(self, m: int) -> tuple[BoundaryVecEnv, np.ndarray]:
        """A new world for slot ``m`` under freshly drawn faults, and its first observation."""
        kind = self.kinds[int(self.rng.integers(len(self.kinds)))]
        factor = float(self.rng.uniform(0.5, 1.5))
        self.kinds_now[m] = kind
        env = BoundaryVecEnv(self.scenario, num_envs=1, **self.env_kwargs,
                             **{**self.overrides, **fault_overrides(self.scenario, kind, factor)})
        env.seed(int(self.rng.integers(2**31)))
        return env, env.reset()

    def reset(self) -> np.ndarray:
        obs = []
        for m in range(len(self.worlds)):
            self.worlds[m], first = self._draw(m)
            obs.append(first)
        return np.concatenate(obs)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        n = self.n_agents
        actions = np.asarray(self._actions)
        out_obs, out_rew, out_done, out_info = [], [], [], []
        for m, env in enumerate(self.worlds):
            obs, rew, done, info = env.step(actions[m * n:(m + 1) * n])
            if env.episode_metrics:  # its episode ended (and it reset): the next one gets new faults
                env.episode_metrics = {}
                self.worlds[m], obs = self._draw(m)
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
            self.rng = np.random.default_rng([seed, 7919])
        return [seed] * self.num_envs
