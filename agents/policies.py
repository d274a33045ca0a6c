"""Policies by name, acting on the world's batched observations.

Every policy here has ``act_batch(obs) -> velocities``: world observations ``(..., D)`` (the
layout of :mod:`swarm_env.observations`) to world-frame velocities ``(..., dim)``, and the
PettingZoo-style ``policy({agent: obs}) -> {agent: action}``.

| spec | policy |
| --- | --- |
| ``snake``, ``snake-faithful``, ``gradient-tangent``, ... | ``baselines.make_policy(name, world)`` |
| ``random`` | ``baselines``' random policy (uniform velocities in ``[-v_max, v_max]``) |
| ``ppo:DIR``, ``sac:DIR`` | the model trained into ``DIR`` by :func:`agents.train.train` (its best checkpoint if any, else the last) |
| ``rllib:DIR`` | the RLlib PPO run in ``DIR`` of :func:`agents.rllib_train.train_rllib` (its final checkpoint; the ``rllib`` extra) |
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from baselines.policies import BatchPolicy
from swarm_env.vector import decode_action, encode_observation

LEARNED_PREFIXES = ("ppo", "sac")


class LearnedPolicy(BatchPolicy):
    """A trained SB3 model with its observation normalisation and frame, as a world policy.

    ``act_batch`` encodes the world observation in the model's frame, normalises it with the saved
    ``VecNormalize`` statistics, takes the model's deterministic action and turns it into a
    world-frame velocity, exactly as :class:`swarm_env.vector.BoundaryVecEnv` did in training.
    Dead agents (all-zero observations) get zero velocity.
    """

    def __init__(
        self,
        model: Any,
        world_layout: Mapping[str, slice],
        *,
        frame: str,
        action_scale: float,
        obs_mean: np.ndarray | None = None,
        obs_var: np.ndarray | None = None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        deterministic: bool = True,
    ) -> None:
        self.model = model
        self.layout = dict(world_layout)
        self.frame = frame
        self.action_scale = float(action_scale)
        self.obs_mean = obs_mean
        self.obs_var = obs_var
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)
        self.deterministic = deterministic

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        """``VecNormalize``'s observation transform with the saved statistics."""
        if self.obs_mean is None:
            return obs.astype(np.float32)
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        alive = np.any(obs != 0, axis=-1)
        features, normal = encode_observation(obs, self.layout, self.frame, alive)
        flat = self.normalise(features.reshape(-1, features.shape[-1]))
        actions, _ = self.model.predict(flat, deterministic=self.deterministic)
        actions = np.asarray(actions).reshape(obs.shape[:-1] + (-1,))
        return decode_action(actions, normal, self.action_scale) * alive[..., None]



def run_config(directory: str | Path) -> dict[str, Any]:
    """The ``config.json`` that :func:`agents.train.train` wrote into ``directory``."""
    path = Path(directory) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: is {directory} a training output directory?")
    return json.loads(path.read_text())


def model_files(directory: str | Path, which: str = "best") -> tuple[Path, Path]:
    """The model and ``VecNormalize`` files of a run: ``which`` is ``"best"`` (falls back to the
    last model when no evaluation has run) or ``"last"``."""
    d = Path(directory)
    if which == "best" and (d / "best_model.zip").is_file():
        return d / "best_model.zip", d / "best_vecnormalize.pkl"
    if which not in ("best", "last"):
        raise ValueError(f"which must be 'best' or 'last', got {which!r}")
    if not (d / "model.zip").is_file():
        raise FileNotFoundError(f"no model.zip or best_model.zip in {d}")
    return d / "model.zip", d / "vecnormalize.pkl"


def load_policy(directory: str | Path, world_layout: Mapping[str, slice], which: str = "best") -> LearnedPolicy:
    """The learned policy of a training run in ``directory`` (see :func:`model_files`)."""
    import pickle

    from stable_baselines3 import PPO, SAC

    config = run_config(directory)
    model_path, norm_path = model_files(directory, which)
    algo = {"ppo": PPO, "sac": SAC}[config["algo"]]
    model = algo.load(model_path, device="cpu")
    kwargs: dict[str, Any] = {}
    if norm_path.is_file():
        with open(norm_path, "rb") as fh:
            norm = pickle.load(fh)
        if norm.norm_obs:
            kwargs = {
                "obs_mean": norm.obs_rms.mean.astype(np.float64),
                "obs_var": norm.obs_rms.var.astype(np.float64),
                "clip_obs": norm.clip_obs,
                "epsilon": norm.epsilon,
            }
    env_kwargs = config["env_kwargs"]
    return LearnedPolicy(
        model, world_layout, frame=env_kwargs["frame"], action_scale=env_kwargs["action_scale"], **kwargs
    )


class _UniformRandom:
    """Stand-in for ``baselines``' random policy when ``baselines`` is not installed."""

    def __init__(self, dim: int, v_max: float, seed: int = 0) -> None:
        self.dim, self.v_max = dim, v_max
        self.rng = np.random.default_rng(seed)

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return self.rng.uniform(-self.v_max, self.v_max, obs.shape[:-1] + (self.dim,))


def make_any_policy(spec: str, world: Any, seed: int = 0) -> Any:
    """The policy named by ``spec`` (see the module table) for a :class:`~swarm_env.world.World`."""
    prefix, _, rest = spec.partition(":")
    if prefix in LEARNED_PREFIXES and rest:
        return load_policy(rest, world.layout)
    if prefix == "rllib" and rest:  # an RLlib run of agents.rllib_train (needs the rllib extra)
        from agents.rllib_train import load_rllib_policy

        return load_rllib_policy(rest, world)
    try:
        import baselines
    except ImportError:
        baselines = None
    if baselines is None:
        if spec == "random":
            return _UniformRandom(world.dim, world.config.v_max, seed)
        raise ImportError(f"policy {spec!r} needs the baselines package (not importable)")
    if spec == "random":
        return baselines.make_policy("random", world, seed=seed)
    return baselines.make_policy(spec, world)
