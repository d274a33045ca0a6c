"""Learned policies acting on the world's batched observations: the SB3 one (:class:`LearnedPolicy`,
:func:`load_policy`) and the observation check every backend's policy makes
(:func:`agents.runs.checked_observations`). Policies by name (``make_any_policy``) are in :mod:`agents.backends`.

Every policy has ``act_batch(obs) -> velocities``: world observations ``(..., D)`` (the
layout of :mod:`swarm_env.observations`) to world-frame velocities ``(..., dim)``, and the
PettingZoo-style ``policy({agent: obs}) -> {agent: action}``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.runs import RunConfig, checked_observations, run_config
from baselines.policies import BatchPolicy
from swarm_env.frames import (
    FRAMES,
    LOCAL_FRAMES,
    PADDED_FRAMES,
    ScalarHistory,
    check_action_power,
    decode_action,
    encode_observation,
    frame_layout,
)


class LearnedPolicy(BatchPolicy):
    """A trained SB3 model with its observation normalisation and frame, as a world policy.

    ``act_batch`` encodes the world observation in the model's frame, normalises it with the saved
    ``VecNormalize`` statistics, takes the model's deterministic action and turns it into a
    world-frame velocity, exactly as :class:`swarm_env.vector.BoundaryVecEnv` did in training.
    Dead agents (all-zero observations) get zero velocity.

    The layout is checked against the model (its observation and action sizes) when the policy
    is built, and every observation against the layout (size, finite real numbers) when it acts.
    """

    def __init__(
        self,
        model: Any,
        world_layout: Mapping[str, slice],
        *,
        frame: str,
        action_scale: float,
        action_power: float = 1.0,
        obs_mean: np.ndarray | None = None,
        obs_var: np.ndarray | None = None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        deterministic: bool = True,
        critic_state: bool = False,
        history: int = 0,
    ) -> None:
        if frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
        self.model = model
        self.layout = dict(world_layout)
        self.frame = frame
        self.action_scale = float(action_scale)
        self.action_power = check_action_power(action_power)
        self.obs_mean = obs_mean
        self.obs_var = obs_var
        self.clip_obs = float(clip_obs)
        self.epsilon = float(epsilon)
        self.deterministic = deterministic
        # a recurrent network (sb3-contrib's LSTM policies) carries its state from step to step
        self.recurrent = is_recurrent(model)
        self._state: tuple[np.ndarray, ...] | None = None
        self.obs_size = max(s.stop for s in self.layout.values())
        self.dim = self.layout["grad_C"].stop - self.layout["grad_C"].start
        if frame in LOCAL_FRAMES and self.dim != 2:
            raise ValueError(f"the gradient frame is 2D only, but this layout is {self.dim}D (grad_C has size {self.dim})")
        local = frame_layout(self.layout, frame)
        # the memory of the run's frame (env_kwargs "history"), kept here step by step as in training
        self.history = ScalarHistory(local, history) if history else None
        actor_size = max(s.stop for s in local.values()) + (self.history.size if history else 0)
        # a centralised critic's block (critic_state) ends the model's input; the actor never reads
        # it, so it is zero-filled here, for any swarm size: its size is what the model takes beyond
        self.critic_pad = self._model_size() - actor_size if critic_state else 0
        self.feature_size = actor_size + self.critic_pad
        self._check_model()

    def _model_size(self) -> int:
        space = getattr(self.model, "observation_space", None)
        if space is None:
            raise ValueError("critic_state needs the model's observation_space to size the critic's block")
        return int(space.shape[-1])

    def _check_model(self) -> None:
        """The model's observation and action sizes, and the statistics', against the layout."""
        space = getattr(self.model, "observation_space", None)
        if space is not None and space.shape[-1:] != (self.feature_size,):
            raise ValueError(
                f"the model takes observations of shape {space.shape} in the {self.frame} frame, but this layout "
                f"(size {self.obs_size}: {', '.join(self.layout)}) gives {self.feature_size}: "
                "it is not the layout the model was trained on"
            )
        action_space = getattr(self.model, "action_space", None)
        expected = 2 if self.frame in LOCAL_FRAMES else self.dim
        if action_space is not None and action_space.shape != (expected,):
            raise ValueError(
                f"the model's actions have shape {action_space.shape}, expected ({expected},) for a "
                f"{self.dim}D layout in the {self.frame} frame"
            )
        for name, stat in (("obs_mean", self.obs_mean), ("obs_var", self.obs_var)):
            if stat is not None and np.shape(stat) != (self.feature_size,):
                raise ValueError(f"{name} must have shape ({self.feature_size},), got {np.shape(stat)}")

    def reset(self) -> None:
        """A new episode starts (:func:`swarm_env.episodes.run_episodes` calls it after each
        reset): forget the memory, if the policy has one."""
        if self.history is not None:
            self.history.reset()
        self._state = None

    def check(self, obs: np.ndarray) -> np.ndarray:
        """``obs`` as float32, or ``ValueError`` naming what is wrong with it."""
        return checked_observations(obs, self.obs_size)

    def normalise(self, obs: np.ndarray) -> np.ndarray:
        """``VecNormalize``'s observation transform with the saved statistics."""
        if self.obs_mean is None:
            return obs.astype(np.float32)
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        obs = self.check(obs)
        alive = np.any(obs != 0, axis=-1)
        features, normal = encode_observation(obs, self.layout, self.frame, alive)
        if self.history is not None:
            features = np.concatenate([features, self.history.block(features, alive)], axis=-1)
        flat = features.reshape(-1, features.shape[-1])
        if self.critic_pad:
            flat = np.concatenate([flat, np.zeros((flat.shape[0], self.critic_pad), np.float32)], axis=1)
        flat = self.normalise(flat)
        if self.recurrent:
            rows = flat.shape[0]
            if self._state is not None and self._state[0].shape[1] != rows:
                raise ValueError(f"a recurrent policy acts on the same agents all episode: it held {self._state[0].shape[1]} "
                                 f"agents' state and was given {rows}; call reset() before a new episode")
            start = np.full(rows, self._state is None)
            actions, self._state = self.model.predict(flat, state=self._state, episode_start=start,
                                                      deterministic=self.deterministic)
        else:
            actions, _ = self.model.predict(flat, deterministic=self.deterministic)
        actions = np.asarray(actions).reshape(obs.shape[:-1] + (-1,))
        return decode_action(actions, normal, self.action_scale, self.action_power) * alive[..., None]


def is_recurrent(model: Any) -> bool:
    """Whether ``model`` (an SB3 model or policy) is one of sb3-contrib's recurrent ones."""
    try:
        from sb3_contrib import RecurrentPPO
        from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
    except ImportError:
        return False
    return isinstance(model, (RecurrentPPO, RecurrentActorCriticPolicy))


def encoding_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The :class:`LearnedPolicy` keywords a run's ``env_kwargs`` fix (its frame, action scale and
    power, critic state and memory), with the defaults of runs that predate a keyword."""
    return {
        "frame": env_kwargs["frame"], "action_scale": env_kwargs["action_scale"],
        "action_power": float(env_kwargs.get("action_power", 1.0)),
        "critic_state": bool(env_kwargs.get("critic_state")), "history": int(env_kwargs.get("history", 0)),
    }


def trained_layout(config: Mapping[str, Any]) -> dict[str, slice]:
    """The observation layout of the world a run (its ``config.json``) was trained on."""
    return RunConfig.of(config).layout()


def check_layout(directory: str | Path, config: Mapping[str, Any], world_layout: Mapping[str, slice]) -> None:
    """``ValueError`` unless the run in ``directory`` can read ``world_layout``: the layout of its
    frame (what the model sees) must be the one it was trained on. In the local frames that
    allows scenarios whose world layouts differ only in blocks the frame drops (``link_age`` of
    message loss), as the fault scenarios do."""
    frame = config["env_kwargs"]["frame"]
    trained, given = trained_layout(config), dict(world_layout)
    expected, seen = trained, given
    if frame in LOCAL_FRAMES and _dim(given) == _dim(trained) == 2:
        expected, seen = frame_layout(trained, frame), frame_layout(given, frame)
    if frame in PADDED_FRAMES:  # any world whose blocks fit the padded layout
        expected = frame_layout(trained, frame)
        try:
            seen = frame_layout(given, frame)
        except ValueError:
            seen = given
    if seen == expected:
        return

    def show(layout: Mapping[str, slice]) -> str:
        return f"size {max(s.stop for s in layout.values())}: " + ", ".join(
            f"{k}[{s.stop - s.start}]" for k, s in layout.items()
        )

    raise ValueError(
        f"{directory} was trained on {config['scenario']!r}, whose observations in the {frame} frame are "
        f"({show(expected)}); the layout given gives ({show(seen)}): use a scenario with the same observation layout"
    )


def _dim(layout: Mapping[str, slice]) -> int:
    return layout["grad_C"].stop - layout["grad_C"].start


def load_policy(directory: str | Path, world_layout: Mapping[str, slice], which: str = "best") -> LearnedPolicy:
    """The learned policy of a policy directory (``policy.json`` + ``policy.safetensors``, see
    :mod:`agents.safe_policy`) for an env with ``world_layout``, which must be the layout it was
    trained on. Never unpickles: a directory with only SB3's zip and pkl files is refused with
    the ``swarm-env convert-policy`` command that converts it. ``which="last"`` loads the run's
    last model (``DIR/last``, which :mod:`agents.train` writes) instead of its best."""
    from agents.safe_policy import load_network

    if which not in ("best", "last"):
        raise ValueError(f"which must be 'best' or 'last', got {which!r}")
    d = Path(directory)
    config = run_config(d)
    check_layout(d, config, world_layout)
    network, norm = load_network(d / "last" if which == "last" else d)
    kwargs: dict[str, Any] = {}
    if norm is not None:
        kwargs = {"obs_mean": np.asarray(norm["obs_mean"]), "obs_var": np.asarray(norm["obs_var"]),
                  "clip_obs": norm["clip_obs"], "epsilon": norm["epsilon"]}
    return LearnedPolicy(network, world_layout, **encoding_kwargs(config["env_kwargs"]), **kwargs)
