"""PPO anchored to the policy it starts from: reinforcement learning that keeps what imitation taught.

Two pilots of reinforcement learning from an imitation-fitted policy lost the fit within 2 M
agent-steps (``docs/guides/generalist.md``, "Imitation"): the reward does not pay for what the
teachers do on the gyres and at N = 100, and the critic starts from another policy's values on an
encoder the fit moved. :class:`AnchoredPPO` is PPO with two changes for that start:

| change | hyper-parameter | what it does |
| --- | --- | --- |
| the anchor | ``anchor_weight`` (``w``) | adds ``w * mean_b ||mu(o_b) - mu_0(o_b)||^2`` to PPO's loss: the squared distance of the policy's mean action from the start's, on the rollout's own observations ``o_b``; ``mu_0`` is the run's warm start (``--warm-start``), frozen, read again from its weights and JSON when the run resumes |
| a critic warm-up | ``critic_warmup`` | for the first ``critic_warmup`` agent-steps PPO's policy term is left out: the critic and the anchor train, so the critic learns this policy's values before the actor follows them |
| a weight per world | ``anchor_by_world`` | ``{pattern: w}``: a sample whose world's label (a training mixture's ``"<draw>/<fault>"``, :class:`agents.mix_env.MixVecEnv`'s ``kinds_now``) matches ``pattern`` (``fnmatch``: ``"*/lag"``, ``"random_gyre/*"``; the first pattern that matches) is anchored with ``w`` instead of ``anchor_weight``; ``None`` (the default) weighs every sample alike |

The anchor is a behaviour-cloning term towards the start, as in DAPG (Rajeswaran et al., 2018),
with the start's actions in place of demonstrations, and the squared distance of the means is the
KL divergence of two Gaussians of the same spread up to a scale. At ``anchor_weight = 0`` and
``critic_warmup = 0`` the loss is PPO's. The anchor leaves the action noise (``log_std``) free.

From the shipped ``generalist_2d`` on the ``generalist_2d_stage2`` recipe it keeps the fit from
``anchor_weight`` 3 up and trains on, level with the start or a little ahead on validation at 12 M
agent-steps (``docs/guides/generalist.md``, "Anchored reinforcement learning"; not shipped).

The policy it trains is an ordinary SB3 PPO policy: it exports, loads and warm-starts as any
other (``algo`` ``"ppo"`` in ``policy.json``). ``agents.train`` builds this class for a PPO run
whose ``anchor_weight`` or ``critic_warmup`` is set.
"""

from __future__ import annotations

import copy
import fnmatch
from collections.abc import Callable, Generator, Mapping
from typing import Any, NamedTuple

import numpy as np
import torch as th
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.utils import explained_variance
from torch.nn import functional

from swarm_env.checks import is_real


def check_anchor(anchor_weight: Any, critic_warmup: Any) -> tuple[float, int]:
    """``(anchor_weight, critic_warmup)`` as numbers, or ``ValueError`` naming the one that is not
    a finite number >= 0 (the weight) or an int >= 0 (the warm-up, in agent-steps)."""
    if not (is_real(anchor_weight) and np.isfinite(anchor_weight) and anchor_weight >= 0):
        raise ValueError(f"hyper-parameter anchor_weight must be a finite number >= 0, got {anchor_weight!r}")
    if isinstance(critic_warmup, bool) or not isinstance(critic_warmup, (int, np.integer)) or critic_warmup < 0:
        raise ValueError(f"hyper-parameter critic_warmup must be an int >= 0 (agent-steps), got {critic_warmup!r}")
    return float(anchor_weight), int(critic_warmup)


def check_anchor_by_world(anchor_by_world: Any) -> dict[str, float] | None:
    """``anchor_by_world`` as ``{pattern: weight}`` (``None`` stays ``None``), or ``ValueError``
    naming what is not a non-empty mapping of string patterns to finite weights >= 0."""
    if anchor_by_world is None:
        return None
    if not isinstance(anchor_by_world, Mapping) or not anchor_by_world:
        raise ValueError("hyper-parameter anchor_by_world must be None or a non-empty mapping {world pattern: weight}, "
                         f"got {anchor_by_world!r}")
    for pattern, w in anchor_by_world.items():
        if not isinstance(pattern, str) or not pattern:
            raise ValueError(f"hyper-parameter anchor_by_world: a pattern must be a non-empty string such as '*/lag', got {pattern!r}")
        if not (is_real(w) and np.isfinite(w) and w >= 0):
            raise ValueError(f"hyper-parameter anchor_by_world[{pattern!r}] must be a finite number >= 0, got {w!r}")
    return {p: float(w) for p, w in anchor_by_world.items()}


def world_weight(label: str, anchor_by_world: Mapping[str, float], default: float) -> float:
    """The anchor weight of a world labelled ``label``: that of the first pattern of
    ``anchor_by_world`` it matches (``fnmatch``), else ``default``."""
    return next((w for p, w in anchor_by_world.items() if fnmatch.fnmatchcase(label, p)), default)


class WeightedSamples(NamedTuple):
    """SB3's ``RolloutBufferSamples`` plus each sample's anchor weight."""

    observations: th.Tensor
    actions: th.Tensor
    old_values: th.Tensor
    old_log_prob: th.Tensor
    advantages: th.Tensor
    returns: th.Tensor
    weights: th.Tensor


class WorldWeightedBuffer(RolloutBuffer):
    """SB3's ``RolloutBuffer`` that also keeps each sample's anchor weight.

    The weight of a sample is that of the world its observation came from. The observation
    added at a step is the one before the step, and an episode that ends at the step has its slot
    redrawn by then, so the buffer stores the weights read after the previous add
    (``next_weights``) and reads the next ones from ``weights_now`` after each add. The shuffle is
    SB3's (the same draws of ``np.random``)."""

    weights_now: Callable[[], np.ndarray] | None = None
    next_weights: np.ndarray | None = None

    def reset(self) -> None:
        self.weights = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)
        super().reset()

    def add(self, *args: Any, **kwargs: Any) -> None:
        if self.weights_now is None or self.next_weights is None:
            raise RuntimeError("WorldWeightedBuffer.add: no weights; AnchoredPPO sets them when learning starts")
        self.weights[self.pos] = self.next_weights
        super().add(*args, **kwargs)
        self.next_weights = self.weights_now()

    def get(self, batch_size: int | None = None) -> Generator[WeightedSamples, None, None]:  # type: ignore[override]
        if not self.generator_ready:
            self.weights = self.swap_and_flatten(self.weights)
        yield from super().get(batch_size)  # type: ignore[misc]

    def _get_samples(self, batch_inds: np.ndarray, env: Any = None) -> WeightedSamples:  # type: ignore[override]
        return WeightedSamples(*super()._get_samples(batch_inds, env), weights=self.to_torch(self.weights[batch_inds].flatten()))


class AnchoredPPO(PPO):
    """SB3's PPO with the anchor and the critic warm-up of the module table. The arguments are
    PPO's, plus ``anchor_weight``, ``critic_warmup`` and ``anchor_by_world``; ``clip_range_vf``
    and ``target_kl`` are refused (the update below does not have them), and so is a
    ``rollout_buffer_class`` with ``anchor_by_world`` (which brings its own,
    :class:`WorldWeightedBuffer`). ``anchor_by_world`` needs a training mixture's vec env (one
    with ``kinds_now`` and ``sizes``, as :class:`agents.mix_env.MixVecEnv`), under any SB3
    wrappers."""

    def __init__(self, *args: Any, anchor_weight: float = 0.0, critic_warmup: int = 0,
                 anchor_by_world: Mapping[str, float] | None = None, **kwargs: Any) -> None:
        self.anchor_weight, self.critic_warmup = check_anchor(anchor_weight, critic_warmup)
        self.anchor_by_world = check_anchor_by_world(anchor_by_world)
        for name in ("clip_range_vf", "target_kl"):
            if kwargs.get(name) is not None:
                raise ValueError(f"AnchoredPPO does not take {name} (got {kwargs[name]!r}); leave it None")
        if self.anchor_by_world is not None:
            if kwargs.get("rollout_buffer_class") is not None:
                raise ValueError("AnchoredPPO with anchor_by_world keeps its own rollout buffer (WorldWeightedBuffer); "
                                 f"got rollout_buffer_class {kwargs['rollout_buffer_class']!r}")
            kwargs["rollout_buffer_class"] = WorldWeightedBuffer
        super().__init__(*args, **kwargs)
        self.anchor_policy: Any = None
        if self.anchor_by_world is not None:
            self._mixture_env()  # refused now, not at the first add

    def _mixture_env(self) -> Any:
        """The training mixture under the SB3 wrappers of ``self.env``, or ``ValueError``."""
        env = self.env
        while not hasattr(env, "kinds_now") and hasattr(env, "venv"):
            env = env.venv
        if not (hasattr(env, "kinds_now") and hasattr(env, "sizes")):
            raise ValueError(f"hyper-parameter anchor_by_world weighs the worlds of a training mixture (swarm-env train "
                             f"--train-mix); the run's env {type(self.env).__name__} has no world labels (kinds_now)")
        return env

    def world_weights(self) -> np.ndarray:
        """The anchor weight of every agent slot of the mixture, for the worlds its slots run now."""
        env = self._mixture_env()
        per_world = [world_weight(label, self.anchor_by_world or {}, self.anchor_weight) for label in env.kinds_now]
        return np.repeat(np.asarray(per_world, dtype=np.float32), env.sizes)

    def _setup_learn(self, *args: Any, **kwargs: Any) -> Any:
        out = super()._setup_learn(*args, **kwargs)
        if self.anchor_by_world is not None:
            self.rollout_buffer.weights_now = self.world_weights
            self.rollout_buffer.next_weights = self.world_weights()  # the worlds of self._last_obs
        return out

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "anchor_policy"]  # read again from the warm start

    def set_anchor(self, policy: Any) -> None:
        """Anchor to ``policy`` (a policy of the same network as the model's): a frozen copy."""
        self.anchor_policy = copy.deepcopy(policy)
        self.anchor_policy.set_training_mode(False)
        for p in self.anchor_policy.parameters():
            p.requires_grad_(False)

    def _evaluate(self, obs: th.Tensor, actions: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor]:
        """``(values, log_prob, entropy, mean action)`` of the policy on ``obs`` in one pass (SB3's
        ``evaluate_actions`` plus the distribution's mean)."""
        policy = self.policy
        features = policy.extract_features(obs)
        if policy.share_features_extractor:
            latent_pi, latent_vf = policy.mlp_extractor(features)
        else:
            latent_pi = policy.mlp_extractor.forward_actor(features[0])
            latent_vf = policy.mlp_extractor.forward_critic(features[1])
        distribution = policy._get_action_dist_from_latent(latent_pi)
        return (policy.value_net(latent_vf).flatten(), distribution.log_prob(actions), distribution.entropy(),
                distribution.distribution.mean)

    def train(self) -> None:
        """One PPO update on the rollout buffer, with the anchor and the warm-up."""
        weighted = self.anchor_by_world is not None
        if (self.anchor_weight or weighted) and self.anchor_policy is None:
            raise RuntimeError("AnchoredPPO.train: anchor_weight or anchor_by_world is set but there is no anchor; call set_anchor(policy) before learn()")
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)
        warm = self.num_timesteps <= self.critic_warmup
        logs: dict[str, list[float]] = {k: [] for k in ("pg", "value", "entropy", "anchor", "kl", "clip")}
        for _ in range(self.n_epochs):
            for data in self.rollout_buffer.get(self.batch_size):
                values, log_prob, entropy, mean = self._evaluate(data.observations, data.actions)
                advantages = data.advantages
                if self.normalize_advantage and len(advantages) > 1:
                    advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
                ratio = th.exp(log_prob - data.old_log_prob)
                policy_loss = -th.min(advantages * ratio, advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean()
                value_loss = functional.mse_loss(data.returns, values)
                entropy_loss = -th.mean(entropy)
                if self.anchor_weight or weighted:
                    with th.no_grad():
                        anchor_mean = self.anchor_policy.get_distribution(data.observations).distribution.mean
                    distance = ((mean - anchor_mean) ** 2).sum(dim=-1)
                    anchor_loss = distance.mean()  # logged unweighted, comparable across runs
                    anchor_term = (data.weights * distance).mean() if weighted else self.anchor_weight * anchor_loss
                else:
                    anchor_loss = anchor_term = th.zeros(())
                loss = (0.0 if warm else 1.0) * policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss \
                    + anchor_term
                self.policy.optimizer.zero_grad()
                loss.backward()
                th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
                with th.no_grad():
                    log_ratio = log_prob - data.old_log_prob
                    logs["kl"].append(float(th.mean((th.exp(log_ratio) - 1) - log_ratio)))
                logs["pg"].append(policy_loss.item())
                logs["value"].append(value_loss.item())
                logs["entropy"].append(entropy_loss.item())
                logs["anchor"].append(anchor_loss.item())
                logs["clip"].append(float(th.mean((th.abs(ratio - 1) > clip_range).float())))
            self._n_updates += 1
        record = self.logger.record
        record("train/policy_gradient_loss", np.mean(logs["pg"]))
        record("train/value_loss", np.mean(logs["value"]))
        record("train/entropy_loss", np.mean(logs["entropy"]))
        record("train/anchor_loss", np.mean(logs["anchor"]))
        record("train/approx_kl", np.mean(logs["kl"]))
        record("train/clip_fraction", np.mean(logs["clip"]))
        record("train/critic_warmup", float(warm))
        record("train/explained_variance", explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten()))
        if hasattr(self.policy, "log_std"):
            record("train/std", th.exp(self.policy.log_std).mean().item())
        record("train/n_updates", self._n_updates, exclude="tensorboard")
        record("train/clip_range", clip_range)
