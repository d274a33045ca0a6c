"""Train one policy shared by every agent: ``swarm-env train``.

The ``sb3`` backend of the registry (:mod:`agents.backends`): ``build_config``, ``run``, ``load``
and ``main``; what it shares with the other backends is in :mod:`agents.runs`.

``train("paper_2d_swarm", algo="ppo", total_steps=20_000_000, num_envs=8, seed=0, out="runs/ppo")``
trains on :class:`swarm_env.vector.BoundaryVecEnv` (one slot per agent, so ``num_envs`` worlds of
``N`` agents give ``num_envs * N`` slots; every step count here is in agent-steps) under
``VecMonitor`` and ``VecNormalize``, and writes into ``out``:

| file | content |
| --- | --- |
| ``config.json`` | the exact call: scenario, algorithm, seeds, env and world overrides, hyper-parameters, versions |
| ``model.zip``, ``vecnormalize.pkl`` | the last model and its observation/reward normalisation |
| ``best_model.zip``, ``best_vecnormalize.pkl``, ``best.json`` | the best model by held-out evaluation |
| ``policy.json``, ``policy.safetensors`` | that best model (the last one if no evaluation ran) as weights + JSON: what ``ppo:DIR`` loads, without pickle (:mod:`agents.safe_policy`) |
| ``last/policy.json``, ``last/policy.safetensors`` | the last model, the same way |
| ``evaluations.csv`` | every periodic evaluation (the metrics of :mod:`agents.evaluate`, and the selection score) |
| ``learning_curve.png`` | those evaluations against agent-steps |
| ``checkpoints/`` | ``model_<steps>_steps.zip`` and ``model_vecnormalize_<steps>_steps.pkl`` |
| ``tb/`` | TensorBoard logs (``tensorboard --logdir out/tb``), with ``eval/*`` scalars |

``resume=DIR`` continues the run in ``DIR`` from its latest checkpoint (or ``model.zip``) with its
saved configuration, up to ``total_steps`` in all (resuming reads the run's own zip and pkl
files, with pickle). Loading ``policy.json`` + ``policy.safetensors``
(:func:`agents.policies.load_policy`) gives the same deterministic actions on any machine: the policy is a plain MLP on CPU and the normalisation is saved with it.

## Defaults and why
- **Observation and action frame** ``frame="gradient"`` for 2D scenarios (see
  :mod:`swarm_env.vector`): observations and actions in the agent's own frame ``(n, t)`` with
  ``n`` along ``grad(C - C0)``. Staying on the boundary and travelling along it is then almost a
  constant action, the same for every agent wherever it is; in the world frame the MLP must learn
  a rotation for each heading, which is what kept earlier attempts sitting on the circle without
  travelling. ``action_scale = 8``: the approach is speed-limited, and the mean error over an
  episode is mostly the approach (measured on ``paper_2d_swarm``, 15 M agent-steps: scale 5 gave
  1.87% mean error, scale 8 gave 1.30%); one step (``8 * dt = 0.08``) is still 4% of the circle's
  radius, fine enough to hold the tracking error near 0.1%.
- **Starts and episodes in training** ``start_jitter = 0.2`` and ``max_cycles = 300``: wider and
  more frequent starts than evaluation, so the approach (where the error is made) is a larger
  share of the samples (with ``0.05`` and 1000-step episodes, stragglers stuck near the bumps'
  peaks stayed off the circle for seconds). Without jitter every seed of a paper scenario has the
  same start and "held-out seeds" would mean nothing.
- **Evaluation** on seeds ``seed + 1_000_000`` and up, never met in training, with
  ``DEFAULT_EVAL_OVERRIDES`` (``start_jitter = 0.05``) and the scenario's own ``max_cycles``.
- **Reward**: the env's ``w_error * (-relative_error) + w_progress * progress + w_collision *
  collision``, with ``w_progress = 0.1`` (the env's default is 0.05): progress pays only within
  ``progress_band`` of the boundary and grows as the error shrinks, so travelling fast and
  tracking closely pull the same way.
- **PPO**: ``n_steps = 64`` per slot, so one rollout is ``64 * E * N`` samples (12 800 for 8 x 25):
  short in time, large in samples, which parameter sharing gives for free; ``batch_size = 3200``
  and ``n_epochs = 5`` (few large minibatches are cheap on CPU and the measured throughput of the
  issue was taken with them); ``gamma = 0.99`` (a 1 s horizon at ``dt = 0.01``, longer than the
  approach), ``gae_lambda = 0.95``, ``clip_range = 0.2``, ``ent_coef = 0``; learning rate
  ``3e-4`` decaying linearly to 0, which with the best-checkpoint selection guards against the
  late collapse seen in early trials; ``log_std_init = -1`` (initial action noise 0.37, i.e. a
  speed noise of about 3 at the action scale 8: exploring, yet not throwing the swarm out of the domain), and
  with ``log_std_final`` the noise capped on a line down to it by the end (:func:`noise_ceiling`); a 64 x 64
  tanh MLP for the actor and the critic.
- **SAC** (``algo="sac"``): the same network, ``batch_size = 1024``, ``learning_starts = 10 000``,
  ``train_freq = 1`` vec-step with ``gradient_steps = 2``; it sees ``E * N`` transitions a step,
  so it is far slower per agent-step than PPO; provided for comparison.
- **Recurrent PPO** (``algo="recurrent_ppo"``, the ``recurrent`` extra: sb3-contrib's
  ``RecurrentPPO``): PPO's settings, with an LSTM of ``lstm_hidden_size = 64`` after the encoder
  for the actor and another for the critic, trained on the rollout's sequences of ``n_steps``; a
  memory in place of the ``history`` window. Its ``policy.json`` names sb3-contrib's
  ``RecurrentActorCriticPolicy`` and loads as ``ppo:DIR``; the loaded policy carries each agent's
  LSTM state through an episode and forgets it at ``reset`` (:class:`agents.policies.LearnedPolicy`).
- **Anchored PPO** (``hyperparams`` ``anchor_weight`` and ``critic_warmup``, with a warm start):
  :class:`agents.anchored.AnchoredPPO`, PPO's loss plus the squared distance of the mean action
  from the warm start's, after a critic warm-up; for training on from an imitation-fitted policy
  without losing the fit. ``anchor_by_world`` (with ``train_mix``) sets the weight per world of
  the mixture, e.g. ``{"*/lag": 3}``. ``link_order`` builds the encoder with its link slots labelled
  (:func:`agents.encoders.with_link_order`), as the shipped ``generalist_2d`` has them.
- **Best checkpoint** by the mean per-agent reward of ``eval_episodes`` held-out episodes of the
  scenario's full length (the task's objective: error, travel and collisions together); the
  relative error, speed along the boundary, coverage and collisions are logged beside it.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from agents.runs import (
    DEFAULT_WORLD_OVERRIDES,
    RunConfig,
    add_key_value_option,
    append_row,
    check_count,
    common_config,
    default_env_kwargs,
    evaluate_held_out,
    is_better,
    jsonable,
    parsed_overrides,
    run_config,
    selection_key,
    set_threads,
    versions,
    world_overrides,
)
from agents.safe_policy import export_policy, normalisation_of
from swarm_env.checks import is_real
from swarm_env.frames import FRAMES
from swarm_env.scenarios import make_config

ALGOS = ("ppo", "sac", "recurrent_ppo")
PPO_DEFAULTS: dict[str, Any] = {
    "learning_rate": 3e-4,
    "lr_schedule": "linear",
    "n_steps": 64,
    "batch_size": 3200,
    "n_epochs": 5,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "clip_range": 0.2,
    "ent_coef": 0.0,
    "vf_coef": 0.5,
    "max_grad_norm": 0.5,
    "net_arch": [64, 64],
    "log_std_init": -1.0,
    "log_std_final": None,
    "encoder": "mlp",
    "critic": "local",
    "link_order": False,
    "anchor_weight": 0.0,
    "critic_warmup": 0,
    "anchor_by_world": None,
}
#: the hyper-parameters of :class:`agents.anchored.AnchoredPPO` (PPO with them at 0 or None)
ANCHOR_KEYS = ("anchor_weight", "critic_warmup", "anchor_by_world")
SAC_DEFAULTS: dict[str, Any] = {
    "learning_rate": 3e-4,
    "lr_schedule": "constant",
    "buffer_size": 1_000_000,
    "learning_starts": 10_000,
    "batch_size": 1024,
    "train_freq": 1,
    "gradient_steps": 2,
    "gamma": 0.99,
    "tau": 0.005,
    "net_arch": [64, 64],
}
#: PPO's, plus the LSTM of sb3-contrib's ``RecurrentPPO`` (one layer of 64 for the actor, and
#: another for the critic), which runs after the encoder and before the ``net_arch`` MLP
RECURRENT_PPO_DEFAULTS: dict[str, Any] = {**PPO_DEFAULTS, "lstm_hidden_size": 64, "n_lstm_layers": 1,
                                          "enable_critic_lstm": True}
DEFAULTS = {"ppo": PPO_DEFAULTS, "sac": SAC_DEFAULTS, "recurrent_ppo": RECURRENT_PPO_DEFAULTS}
#: the algorithms trained by PPO's loss (the encoders and the noise ceiling apply to them)
PPO_FAMILY = ("ppo", "recurrent_ppo")
#: the LSTM's keywords, which go to the policy, not to the algorithm
LSTM_KEYWORDS = ("lstm_hidden_size", "n_lstm_layers", "enable_critic_lstm")


def recurrent_ppo_class() -> type:
    """sb3-contrib's ``RecurrentPPO``, or ``ImportError`` naming the extra that installs it."""
    try:
        from sb3_contrib import RecurrentPPO
    except ImportError as exc:
        raise ImportError("algo 'recurrent_ppo' needs sb3-contrib: pip install 'swarm-env[recurrent]'") from exc
    return RecurrentPPO


def is_anchored(hyperparams: dict[str, Any]) -> bool:
    """Whether a run's ``hyperparams`` ask for :class:`agents.anchored.AnchoredPPO` (an anchor or a
    critic warm-up; configs from before the option have neither)."""
    return any(hyperparams.get(k, 0) for k in ANCHOR_KEYS)


def algo_class(algo: str, hyperparams: dict[str, Any] | None = None) -> type:
    """The SB3 (or sb3-contrib) class that trains ``algo`` with ``hyperparams``: PPO with an anchor
    is :class:`agents.anchored.AnchoredPPO`."""
    if algo == "ppo" and is_anchored(hyperparams or {}):
        from agents.anchored import AnchoredPPO

        return AnchoredPPO
    if algo == "recurrent_ppo":
        return recurrent_ppo_class()
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


class LinearDecay:
    """Learning-rate schedule ``initial * progress_remaining``, never below 0 (picklable, unlike a
    lambda). SB3's ``progress_remaining`` is ``1 - steps / total_steps``, which a rollout that
    overshoots the budget takes below 0: unclamped, a budget smaller than one rollout (64 steps of
    every slot) trained at a negative rate, i.e. up the loss."""

    def __init__(self, initial: float) -> None:
        self.initial = float(initial)

    def __call__(self, progress_remaining: float) -> float:
        return self.initial * max(progress_remaining, 0.0)


# ---------------------------------------------------------------------------- configuration
def checked_hyperparams(algo: str, hyperparams: dict[str, Any] | None) -> dict[str, Any]:
    """``algo``'s defaults updated with ``hyperparams``, or ``TypeError`` / ``ValueError`` naming
    the hyper-parameter that is unknown or out of range (and ``ImportError`` naming the extra
    when ``recurrent_ppo``'s sb3-contrib is missing)."""
    if algo == "recurrent_ppo":
        recurrent_ppo_class()  # refused before anything runs when sb3-contrib is missing
    hp = dict(DEFAULTS[algo])
    unknown = sorted(set(hyperparams or {}) - set(hp))
    if unknown:
        raise TypeError(f"unknown hyper-parameter(s) {unknown} for {algo}; valid: {sorted(hp)}")
    hp.update(hyperparams or {})
    if algo == "recurrent_ppo":
        if hp["critic"] != "local":
            raise ValueError(f"algo 'recurrent_ppo' takes critic 'local' (its critic has its own LSTM), got {hp['critic']!r}")
        for name in ("lstm_hidden_size", "n_lstm_layers"):
            check_count(f"hyper-parameter {name}", hp[name])
    if algo in PPO_FAMILY:
        from agents.encoders import CRITICS, ENCODERS

        if hp["encoder"] not in ENCODERS:
            raise ValueError(f"hyper-parameter encoder must be one of {ENCODERS}, got {hp['encoder']!r}")
        if hp["critic"] not in CRITICS:
            raise ValueError(f"hyper-parameter critic must be one of {CRITICS}, got {hp['critic']!r}")
        if not isinstance(hp["link_order"], bool):
            raise ValueError(f"hyper-parameter link_order must be True or False, got {hp['link_order']!r}")
        if hp["link_order"] and hp["encoder"] == "mlp":
            raise ValueError("hyper-parameter link_order labels the link slots of the 'deepsets' and 'attention' encoders, "
                             "not of encoder 'mlp'")
        from agents.anchored import check_anchor, check_anchor_by_world

        check_anchor(hp["anchor_weight"], hp["critic_warmup"])
        check_anchor_by_world(hp["anchor_by_world"])
        if algo != "ppo" and is_anchored(hp):
            raise ValueError(f"hyper-parameters {', '.join(ANCHOR_KEYS)} are PPO's (agents.anchored), not {algo}'s")
        final = hp["log_std_final"]
        if final is not None and not (is_real(final) and np.isfinite(final) and final < hp["log_std_init"]):
            raise ValueError(f"hyper-parameter log_std_final must be None or a number below log_std_init "
                             f"({hp['log_std_init']!r}), got {final!r}")
    return hp


def build_config(
    scenario: str,
    algo: str,
    total_steps: int,
    num_envs: int,
    seed: int,
    env_overrides: dict[str, Any],
    hyperparams: dict[str, Any] | None,
    env_kwargs: dict[str, Any] | None,
    eval_every: int,
    eval_episodes: int,
    checkpoint_every: int,
    threads: int,
    eval_steps: int | None = None,
    eval_overrides: dict[str, Any] | None = None,
    train_faults: list[str] | None = None,
    train_mix: str | None = None,
    closing_penalty: dict[str, Any] | None = None,
    warm_start: str | None = None,
) -> dict[str, Any]:
    """The JSON-able description of a run (what ``config.json`` holds)."""
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    counts = {
        "total_steps": total_steps,
        "num_envs": num_envs,
        "eval_every": eval_every,
        "eval_episodes": eval_episodes,
        "checkpoint_every": checkpoint_every,
        "threads": threads,
        **({} if eval_steps is None else {"eval_steps": eval_steps}),
    }
    for name, value in counts.items():
        check_count(name, value)
    common = common_config(scenario, seed, env_overrides, eval_overrides, eval_episodes, eval_steps)
    hp = checked_hyperparams(algo, hyperparams)
    kwargs = {**default_env_kwargs(scenario, world_overrides(common)), **(env_kwargs or {})}
    if hp.get("critic") == "central":
        kwargs["critic_state"] = True
    if train_faults:
        from agents.fault_mix import check_fault_kinds

        check_fault_kinds(scenario, train_faults)
    slots = int(num_envs) * common["world_config"]["n_agents"]
    if train_mix is not None:
        from agents.world_mix import get_mixture

        if train_faults:
            raise ValueError("train_mix draws its own faults: give train_mix or train_faults, not both")
        slots = sum(get_mixture(train_mix).sizes)  # the mixture fixes its worlds; num_envs is unused
    from agents.closing import checked_closing_penalty

    closing = checked_closing_penalty(closing_penalty)
    if warm_start is not None and algo != "ppo":
        raise ValueError(f"warm_start starts a PPO run from a PPO policy, got algo {algo!r}")
    for key in ("anchor_weight", "anchor_by_world"):
        if hp.get(key) and warm_start is None:
            raise ValueError(f"hyper-parameter {key} {hp[key]!r} anchors the run to its warm start: give warm_start")
    from agents.warm_start import checked_warm_start

    start = checked_warm_start(warm_start)
    return {
        "scenario": scenario,
        "algo": algo,
        "total_steps": int(total_steps),
        "num_envs": int(num_envs),
        "slots": slots,
        "seed": common["seed"],
        "eval_seed": common["eval_seed"],
        "env_kwargs": kwargs,
        "world_overrides": common["world_overrides"],
        "world_config": common["world_config"],
        "hyperparams": hp,
        "eval_every": int(eval_every),
        "eval_episodes": common["eval_episodes"],
        "eval_steps": common["eval_steps"],
        "eval_overrides": common["eval_overrides"],
        "checkpoint_every": int(checkpoint_every),
        "threads": int(threads),
        "train_faults": list(train_faults or []),
        "train_mix": train_mix,
        **({} if closing is None else {"closing_penalty": closing}),
        **({} if start is None else {"warm_start": start}),
        "versions": versions(),
    }


def leaving_pays(config: dict[str, Any]) -> str | None:
    """Why an agent of the run ``config`` would earn more by leaving the domain (where its
    episode ends and it is paid nothing more) than by staying, or None: with an ``alive_bonus``,
    when the error term at 100% relative error, or the closing-speed term's weight, costs more a
    step than the bonus pays; on a mixture (``train_mix``), in each of its draws, with the draw's own
    overrides over the run's (a draw may carry reward terms). Two pilots trained that way lost their agents to the domain's edge
    (:doc:`/guides/generalist`, "Two safety levers"); the cost of a collision is meant to exceed it."""
    from swarm_env.kernels.records import step_params
    from swarm_env.rewards import reward_terms

    worlds = [("", config["scenario"], {})]
    if config.get("train_mix"):  # a mixture's draws may carry their own reward terms
        from agents.world_mix import get_mixture

        worlds = [(f" (draw {d.label!r} of {config['train_mix']!r})", d.scenario, dict(d.overrides))
                  for d in get_mixture(config["train_mix"]).draws]
    closing = float((config.get("closing_penalty") or {}).get("weight", 0.0))
    for where, scenario, overrides in worlds:
        try:
            world = make_config(scenario, **{**config["world_overrides"], **overrides})
        except TypeError as exc:  # a draw's override that is no field of its scenario
            raise TypeError(f"{exc}{where}") from exc
        bonus = float(world.alive_bonus)
        if bonus <= 0:
            continue
        still = np.zeros((1, 1, world.dim))  # one agent at 100% relative error, alone: the env's own error term
        terms, _ = reward_terms(step_params(world), still, still, np.ones((1, 1)), np.full((1, 1, 1), np.inf),
                                np.ones((1, 1), bool))
        lost = -float(world.w_error * terms["error"][0, 0])
        for what, cost in (("the error term at 100% relative error", lost), ("the closing-speed term at its worst", closing)):
            if cost > bonus:
                return (f"{what} costs {cost:.2f} a step{where}, more than alive_bonus {bonus:g} pays: an agent far "
                        f"from the boundary earns more by leaving the domain; raise alive_bonus above {cost:.2f} or "
                        "lower the term")
    return None


def make_vec_env(config: dict[str, Any]) -> Any:
    """The training env of ``config``: ``VecMonitor(BoundaryVecEnv)`` (not yet normalised), with
    the closing-speed term of :mod:`agents.closing` inside the monitor when the config sets one."""
    from stable_baselines3.common.vec_env import VecMonitor

    from swarm_env.vector import BoundaryVecEnv

    if config.get("train_mix"):
        from agents.world_mix import WorldMixVecEnv

        env = WorldMixVecEnv(config["train_mix"], seed=config["seed"], env_kwargs=config["env_kwargs"],
                             overrides=world_overrides(config))
    elif config.get("train_faults"):
        from agents.fault_mix import FaultMixVecEnv

        env = FaultMixVecEnv(config["scenario"], config["num_envs"], config["train_faults"], seed=config["seed"],
                             env_kwargs=config["env_kwargs"], overrides=world_overrides(config))
    else:
        env = BoundaryVecEnv(
            config["scenario"], num_envs=config["num_envs"], **config["env_kwargs"], **world_overrides(config)
        )
    if config.get("closing_penalty"):
        from agents.closing import ClosingPenalty

        env = ClosingPenalty(env, **config["closing_penalty"])
    return VecMonitor(env)


def normalised_env(config: dict[str, Any], venv: Any) -> Any:
    """A new run's ``VecNormalize`` around ``venv`` (rewards always; observations except for the
    deepsets encoder, which reads the masks as 0 and 1)."""
    from stable_baselines3.common.vec_env import VecNormalize

    norm_obs = config["hyperparams"].get("encoder", "mlp") == "mlp"
    return VecNormalize(venv, norm_obs=norm_obs, norm_reward=True, clip_obs=10.0, gamma=config["hyperparams"]["gamma"])


def make_model(config: dict[str, Any], venv: Any, tensorboard_log: str | None) -> Any:
    """A fresh SB3 (or sb3-contrib) model of ``config`` on ``venv``."""
    hp = dict(config["hyperparams"])
    lr = hp.pop("learning_rate")
    schedule = hp.pop("lr_schedule")
    learning_rate = LinearDecay(lr) if schedule == "linear" else lr
    net = hp.pop("net_arch")
    common = {"seed": config["seed"], "device": "cpu", "verbose": 0, "tensorboard_log": tensorboard_log}
    algo_cls = algo_class(config["algo"], hp)
    if config["algo"] in PPO_FAMILY:
        policy_kwargs = {"net_arch": {"pi": list(net), "vf": list(net)}, "log_std_init": hp.pop("log_std_init")}
        hp.pop("log_std_final", None)  # a callback's (noise_ceiling), not PPO's
        encoder, critic = hp.pop("encoder", "mlp"), hp.pop("critic", "local")
        link_order = hp.pop("link_order", False)
        if not is_anchored(hp):  # AnchoredPPO takes them; PPO does not
            for key in ANCHOR_KEYS:
                hp.pop(key, None)
        recurrent = config["algo"] == "recurrent_ppo"
        policy: Any = "MlpLstmPolicy" if recurrent else "MlpPolicy"
        policy_kwargs |= {name: hp.pop(name) for name in LSTM_KEYWORDS if recurrent}
        if (encoder, critic) != ("mlp", "local"):
            from agents.encoders import SwarmFeatures, SwarmPolicy

            layout = {k: (s.start, s.stop) for k, s in venv.get_attr("obs_layout", [0])[0].items()}
            # a local critic reads the actor's features, so the LSTM policy takes the encoder as it is
            policy = policy if recurrent else SwarmPolicy
            policy_kwargs |= {"features_extractor_class": SwarmFeatures,
                              "features_extractor_kwargs": {"layout": layout, "encoder": encoder, "critic": critic,
                                                            **({"link_order": True} if link_order else {})}}
        return algo_cls(policy, venv, learning_rate=learning_rate, policy_kwargs=policy_kwargs, **hp, **common)
    policy_kwargs = {"net_arch": list(net)}
    return algo_cls("MlpPolicy", venv, learning_rate=learning_rate, policy_kwargs=policy_kwargs, **hp, **common)


def noise_ceiling(config: dict[str, Any]) -> Any:
    """The callback that lowers the action noise on a schedule, or None: with ``log_std_final`` in
    the PPO hyperparameters, before each rollout every ``log_std`` is capped at the line from
    ``log_std_init`` (at step 0) to ``log_std_final`` (at ``total_steps``). A cap, not a value:
    PPO may lower the noise faster, never keep it above the line. Without it the generalist's
    noise stayed at 0.16 of the action range (``log_std`` -1.86) and its mean action was too
    coarse to hold the boundary closer than 0.75%, where the single-world policy, at -3.17, held
    0.02% (docs/guides/generalist.md)."""
    hp = config["hyperparams"]
    if config["algo"] not in PPO_FAMILY or hp.get("log_std_final") is None:
        return None
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    start, final, total = float(hp["log_std_init"]), float(hp["log_std_final"]), float(config["total_steps"])

    class NoiseCeiling(BaseCallback):
        def _on_rollout_start(self) -> None:
            cap = start + (final - start) * min(1.0, self.model.num_timesteps / total)
            with torch.no_grad():
                self.model.policy.log_std.clamp_(max=cap)

        def _on_step(self) -> bool:
            return True

    return NoiseCeiling()


# ---------------------------------------------------------------------------- evaluation during training
def learned_policy_from(model: Any, venv: Any, world_layout: dict[str, slice], env_kwargs: dict[str, Any]) -> Any:
    """The in-memory ``model`` with the current ``VecNormalize`` statistics as a world policy."""
    from agents.policies import LearnedPolicy, encoding_kwargs

    norm = venv if hasattr(venv, "obs_rms") else None
    stats: dict[str, Any] = {}
    if norm is not None and norm.norm_obs:
        stats = {
            "obs_mean": norm.obs_rms.mean.copy(),
            "obs_var": norm.obs_rms.var.copy(),
            "clip_obs": norm.clip_obs,
            "epsilon": norm.epsilon,
        }
    return LearnedPolicy(model, world_layout, **encoding_kwargs(env_kwargs), **stats)


def evaluate_model(model: Any, venv: Any, config: dict[str, Any], steps: int | None = None) -> dict[str, float]:
    """Held-out evaluation (:func:`agents.runs.evaluate_held_out`) of the in-memory ``model``:
    the metrics of :func:`agents.metrics.summarise` and ``reward``, the mean reward per living
    agent-step (the selection score)."""
    from swarm_env.world import World

    def policy_for(world_config: Any) -> Any:
        layout = World(world_config, 1).layout
        policy = learned_policy_from(model, venv, layout, config["env_kwargs"])
        margin = config["env_kwargs"].get("shield")
        if margin is not None:  # trained behind the shield: evaluated (and its best model picked) behind it
            from agents.shield import SeparationShield

            policy = SeparationShield(policy, layout, world_config.dt, world_config.min_distance, margin)
        return policy

    if config.get("train_mix"):  # every validation world of the mixture (agents.world_mix)
        from agents.world_mix import evaluate_mixture

        return evaluate_mixture(policy_for, config, steps)
    return evaluate_held_out(policy_for(RunConfig.of(config).held_out_world()), config, steps)


def _eval_callback_class() -> type:
    from stable_baselines3.common.callbacks import BaseCallback

    class HeldOutEvaluation(BaseCallback):
        """Every ``eval_every`` agent-steps: evaluate on held-out seeds, log, keep the best."""

        def __init__(self, config: dict[str, Any], out: Path, best_score: float = -np.inf, last_eval: int = 0) -> None:
            super().__init__()
            self.config = config
            self.out = out
            self.best_score = best_score
            self.last_eval = last_eval

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last_eval >= self.config["eval_every"]:
                self.run()
            return True

        def run(self) -> dict[str, float]:
            self.last_eval = self.num_timesteps
            venv = self.model.get_vec_normalize_env()
            figures = evaluate_model(self.model, venv, self.config)
            for key, value in figures.items():
                self.logger.record(f"eval/{key}", value)
            row = {"steps": self.num_timesteps, "wall_time": round(time.time(), 1), **figures}
            append_row(self.out / "evaluations.csv", row)
            key = selection_key(self.config)
            if is_better(figures, self.best_score, key):
                self.best_score = figures[key]
                self.model.save(self.out / "best_model.zip")
                if venv is not None:
                    venv.save(str(self.out / "best_vecnormalize.pkl"))
                # the run's shareable policy: weights + JSON, loaded without pickle (agents.safe_policy)
                export_policy(self.model.policy, self.out, normalisation_of(venv), self.config["algo"])
                (self.out / "best.json").write_text(json.dumps(jsonable(row), indent=2))
            return figures

    return HeldOutEvaluation


def plot_learning_curve(
    run_dir: str | Path,
    path: str | Path | None = None,
    reference: dict | None = None,
    reference_label: str = "reference",
) -> Path:
    """``learning_curve.png``: held-out mean and tracking error and speed along the boundary
    against agent-steps, from ``evaluations.csv``; ``reference`` (e.g. the snake's row of
    :func:`agents.evaluate.evaluate`) draws its figures as dashed lines."""
    from swarm_env.render import _pyplot

    run_dir = Path(run_dir)
    rows = list(csv.DictReader(open(run_dir / "evaluations.csv")))
    steps = np.array([float(r["steps"]) for r in rows])
    plt = _pyplot()
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9.0, 3.4), dpi=100)
    for key, label in (("mean_error", "mean relative error"), ("tracking_error", "tracking error (2nd half)")):
        ax1.plot(steps, [float(r[key]) for r in rows], marker=".", label=label)
        if reference is not None:
            label = f"{reference_label} (dashed)" if key == "mean_error" else None
            ax1.axhline(reference[key], ls="--", lw=0.8, color=ax1.lines[-1].get_color(), label=label)
    ax1.set_yscale("log")
    ax1.set_xlabel("agent-steps")
    ax1.legend(fontsize=8)
    ax1.grid(True, which="both", alpha=0.3)
    ax2.plot(steps, [float(r["speed_along"]) for r in rows], marker=".", color="tab:green", label="speed along")
    if reference is not None:
        ax2.axhline(reference["speed_along"], ls="--", lw=0.8, color="tab:green", label=reference_label)
    ax2.set_xlabel("agent-steps")
    ax2.legend(fontsize=8)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"held-out evaluation during training ({run_dir.name})", fontsize=9)
    fig.tight_layout()
    path = Path(path) if path is not None else run_dir / "learning_curve.png"
    fig.savefig(path)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------- the run
def _latest_checkpoint(out: Path) -> tuple[Path, Path] | None:
    ckpts = sorted(
        (out / "checkpoints").glob("model_*_steps.zip"),
        key=lambda p: int(p.stem.split("_")[-2]),
    )
    ckpts = [p for p in ckpts if "vecnormalize" not in p.name]
    if ckpts:
        steps = ckpts[-1].stem.split("_")[-2]
        return ckpts[-1], out / "checkpoints" / f"model_vecnormalize_{steps}_steps.pkl"
    if (out / "model.zip").is_file():
        return out / "model.zip", out / "vecnormalize.pkl"
    return None


def train(
    scenario: str = "paper_2d_swarm",
    algo: str = "ppo",
    total_steps: int = 20_000_000,
    num_envs: int = 8,
    seed: int = 0,
    out: str | Path | None = None,
    resume: str | Path | None = None,
    *,
    hyperparams: dict[str, Any] | None = None,
    env_kwargs: dict[str, Any] | None = None,
    eval_every: int = 1_000_000,
    eval_episodes: int = 4,
    eval_steps: int | None = None,
    eval_overrides: dict[str, Any] | None = None,
    checkpoint_every: int = 2_000_000,
    threads: int = 1,
    progress_bar: bool = True,
    train_faults: list[str] | None = None,
    train_mix: str | None = None,
    closing_penalty: dict[str, Any] | None = None,
    warm_start: str | None = None,
    **env_overrides: Any,
) -> dict[str, Any]:
    """Train ``algo`` on ``scenario`` for ``total_steps`` agent-steps; returns the final held-out
    evaluation (see the module docstring for the files written into ``out``).

    Args:
        scenario: a scenario name.
        algo: ``"ppo"`` (default), ``"sac"``, or ``"recurrent_ppo"`` (sb3-contrib's ``RecurrentPPO``,
            the ``recurrent`` extra: an LSTM between the encoder and the MLP, in place of a
            ``history`` window).
        total_steps: agent-steps in all (a resumed run continues up to this count).
        num_envs: worlds stepped together (the VecEnv has ``num_envs * n_agents`` slots).
        seed: seeds the networks, the action noise and the worlds; evaluation uses
            ``seed + 1_000_000``.
        out: the output directory (created; default ``runs/<algo>``).
        resume: a previous run's directory: continue it (its ``config.json`` wins over the other
            arguments except ``total_steps``; ``out`` defaults to it).
        hyperparams: overrides of ``PPO_DEFAULTS`` / ``SAC_DEFAULTS``.
        env_kwargs: ``frame``, ``action_scale``, ``history`` and ``shield`` of
            :class:`~swarm_env.vector.BoundaryVecEnv`.
        eval_every, eval_episodes, checkpoint_every: in agent-steps and episodes.
        eval_steps: steps of each evaluation episode (default: the scenario's ``max_cycles``).
        eval_overrides: WorldConfig fields for evaluation on top of the training ones and of
            ``DEFAULT_EVAL_OVERRIDES``; ``max_cycles`` is the scenario's unless given here.
        threads: torch and numba threads (see :func:`set_threads`).
        progress_bar: show SB3's progress bar.
        train_faults: fault kinds drawn at random per episode in training
            (:mod:`agents.fault_mix`), e.g. ``["clean", "noisy", "failures", "lossy", "lag"]``.
        train_mix: a training mixture of :mod:`agents.world_mix` (e.g. ``"generalist_2d"``):
            worlds, sizes and faults drawn per episode, the best model chosen on its validation
            worlds; ``scenario`` is then the world the run's layout is recorded from and
            ``num_envs`` is unused.
        closing_penalty: ``{"weight": W, "horizon": H}``, a training-only reward term on the
            speed at which agents close on each other (:mod:`agents.closing`); ``None``: none.
        warm_start: a PPO policy to start the network from (``pretrained:NAME``, ``ppo:DIR``,
            ``ppo:DIR@last``; :mod:`agents.warm_start`), read without pickle; ``None``: a random start.
        **env_overrides: WorldConfig fields (on top of ``DEFAULT_WORLD_OVERRIDES``).
    """
    if resume is not None:
        if warm_start is not None:
            raise ValueError("warm_start starts a new run; a resumed run continues its own model: drop warm_start")
        check_count("total_steps", total_steps)
        resume = Path(resume)
        config = run_config(resume)
        if _latest_checkpoint(resume) is None:
            raise FileNotFoundError(f"nothing to resume in {resume}: no checkpoint and no model.zip")
        config["total_steps"] = int(total_steps)
        out = resume if out is None else out
    else:
        config = build_config(
            scenario,
            algo,
            total_steps,
            num_envs,
            seed,
            env_overrides,
            hyperparams,
            env_kwargs,
            eval_every,
            eval_episodes,
            checkpoint_every,
            threads,
            eval_steps,
            eval_overrides,
            train_faults,
            train_mix,
            closing_penalty,
            warm_start,
        )
    out = Path(f"runs/{config['algo']}" if out is None else out)
    if resume is None and (why := leaving_pays(config)):
        warnings.warn(why, UserWarning, stacklevel=2)
    return run(config, out, resume, threads=threads, progress_bar=progress_bar)


def run(
    config: dict[str, Any],
    out: str | Path,
    resume: str | Path | None = None,
    *,
    threads: int | None = None,
    progress_bar: bool = True,
    from_last: bool = False,
) -> dict[str, Any]:
    """Train the run ``config`` (of :func:`build_config`, or a resumed run's ``config.json``) into
    ``out``, continuing the run in ``resume`` when given (from its latest checkpoint, or with
    ``from_last`` from the model it ended with, ``model.zip``), with ``threads`` torch and numba
    threads (default the config's); returns the final held-out evaluation."""
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.vec_env import VecNormalize

    set_threads(config["threads"] if threads is None else threads)
    found = None
    if resume is not None:
        resume = Path(resume)
        found = _latest_checkpoint(resume)  # looked up before config.json is rewritten, used below
        if from_last and (resume / "model.zip").is_file():
            found = resume / "model.zip", resume / "vecnormalize.pkl"
        if found is None:
            raise FileNotFoundError(f"nothing to resume in {resume}: no checkpoint and no model.zip")
    out = Path(out)
    venv = make_vec_env(config)
    gamma = config["hyperparams"]["gamma"]
    tb = str(out / "tb")
    best_score, last_eval = -np.inf, 0
    if resume is not None:
        model_path, norm_path = found
        venv = VecNormalize.load(str(norm_path), venv) if norm_path.is_file() else VecNormalize(venv, gamma=gamma)
        model = algo_class(config["algo"], config["hyperparams"]).load(model_path, env=venv, device="cpu", tensorboard_log=tb)
        if (resume / "best.json").is_file():
            best = json.loads((resume / "best.json").read_text())
            # a best.json from before a mixture run's selection key (log_error_score) ranks nothing
            best_score, last_eval = float(best.get(selection_key(config), -np.inf)), int(model.num_timesteps)
    else:
        venv = normalised_env(config, venv)
        model = make_model(config, venv, tb)
        if config.get("warm_start"):
            from agents.warm_start import warm_start

            warm_start(model, venv, config["warm_start"], config["env_kwargs"])  # refuses a policy that does not fit, before out is written
    if config.get("warm_start") and is_anchored(config["hyperparams"]):
        from agents.safe_policy import load_network
        from agents.warm_start import policy_directory

        model.set_anchor(load_network(policy_directory(config["warm_start"]["policy"]))[0])  # fresh or resumed
    out.mkdir(parents=True, exist_ok=True)
    (out / "config.json").write_text(json.dumps(config, indent=2))
    slots = venv.num_envs
    evaluation = _eval_callback_class()(config, out, best_score, last_eval)
    checkpoints = CheckpointCallback(
        save_freq=max(1, config["checkpoint_every"] // slots),
        save_path=str(out / "checkpoints"),
        name_prefix="model",
        save_vecnormalize=True,
    )
    remaining = config["total_steps"] - model.num_timesteps
    started = time.perf_counter()
    if remaining > 0:
        model.learn(
            total_timesteps=remaining,
            callback=CallbackList([c for c in (checkpoints, evaluation, noise_ceiling(config)) if c is not None]),
            progress_bar=progress_bar,
            reset_num_timesteps=resume is None,
            tb_log_name=config["algo"],
        )
    elapsed = time.perf_counter() - started
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    export_policy(model.policy, out / "last", normalisation_of(venv), config["algo"])
    if not (out / "best.json").is_file():  # no evaluation kept a best model: the last one is the run's policy
        export_policy(model.policy, out, normalisation_of(venv), config["algo"])
    evaluation.init_callback(model)
    final = evaluation.run()
    config["finished"] = {
        "steps": int(model.num_timesteps),
        "seconds": round(elapsed, 1),
        "agent_steps_per_second": round(max(remaining, 0) / elapsed, 1) if elapsed > 0 else None,
        "final_evaluation": jsonable(final),
    }
    (out / "config.json").write_text(json.dumps(config, indent=2))
    plot_learning_curve(out)
    venv.close()
    return final


def fine_tune(
    directory: str | Path, extra_steps: int, hyperparams: dict[str, Any], *, threads: int | None = None,
    progress_bar: bool = True,
) -> dict[str, Any]:
    """Continue the finished run in ``directory`` from the model it ended with for ``extra_steps``
    more agent-steps, with ``hyperparams`` changed (e.g. ``log_std_final``, whose line then runs
    to the new total), in place; returns the final held-out evaluation. The learning rate's linear
    decay is over the new total, so it restarts from ``extra_steps / total`` of its initial value."""
    check_count("extra_steps", extra_steps)
    directory = Path(directory)
    config = run_config(directory)
    if "finished" not in config:
        raise ValueError(f"the run in {directory} has not finished: fine-tune a finished run")
    if set(hyperparams) - {"log_std_final"}:  # the others live in the saved model (its optimiser, its schedule)
        raise ValueError(f"a fine-tune changes log_std_final only, got {sorted(hyperparams)}")
    config["hyperparams"] = {**config["hyperparams"], **hyperparams}
    config["fine_tuned"] = {"from_steps": config.pop("finished")["steps"], "hyperparams": dict(hyperparams)}
    config["total_steps"] = int(config["fine_tuned"]["from_steps"]) + int(extra_steps)
    (directory / "config.json").write_text(json.dumps(config, indent=2))
    return run(config, directory, directory, threads=threads, progress_bar=progress_bar, from_last=True)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``swarm-env train`` (the SB3 backend): scenario, algorithm, budget,
    seeds, evaluation, frame, shield, faults, hyperparameters and world overrides."""
    from swarm_env.argtypes import at_least_one, existing_dir, non_negative_int, positive_float, positive_int
    from swarm_env.scenarios import list_scenarios

    p = argparse.ArgumentParser(prog="swarm-env train", description="Train a policy shared by all agents (SB3).")
    p.add_argument(
        "--backend",
        choices=("sb3",),  # the others are dispatched before this parser (agents.backends.train_main)
        default="sb3",
        metavar="{sb3,rllib,benchmarl}",
        help="sb3 (this parser); rllib and benchmarl: see swarm-env train --backend rllib -h, --backend benchmarl -h",
    )
    p.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    p.add_argument("--algo", choices=ALGOS, default="ppo")
    p.add_argument("--recipe", default=None, metavar="NAME",
                   help="a shipped model's whole recipe (agents.recipes), e.g. generalist_3d_stage1; only --seed, --out, "
                        "--threads, --total-steps, --warm-start and --no-progress-bar may be given with it")
    p.add_argument("--total-steps", type=positive_int, default=None, help="agent-steps in all (default 20 M)")
    p.add_argument(
        "--num-envs", type=positive_int, default=8, help="worlds stepped together (slots = worlds x agents)"
    )
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--out", default=None, help="output directory (default runs/<algo>, or the --resume directory)")
    p.add_argument("--resume", type=existing_dir, default=None, metavar="DIR", help="continue the run in DIR")
    p.add_argument("--eval-every", type=positive_int, default=1_000_000)
    p.add_argument("--eval-episodes", type=positive_int, default=4)
    p.add_argument("--eval-steps", type=positive_int, default=None, help="steps per evaluation episode")
    p.add_argument("--checkpoint-every", type=positive_int, default=2_000_000)
    p.add_argument("--frame", choices=FRAMES, default=None)
    p.add_argument("--action-scale", type=positive_float, default=None)
    p.add_argument("--action-power", type=at_least_one, default=None, metavar="P",
                   help="curve each action component as sign(a) |a|^P (1: linear; above 1 a hovering agent's noise is smaller)")
    p.add_argument("--threads", type=positive_int, default=1)
    p.add_argument("--history", type=positive_int, default=None, metavar="K",
                   help="a memory: the frame's distance blocks at the K previous steps (local frames)")
    p.add_argument("--shield", type=positive_float, default=None, metavar="MARGIN",
                   help="train behind the separation shield (keep = MARGIN x min_distance; evaluate with ppo:DIR+shield)")
    p.add_argument("--train-faults", default=None, metavar="KINDS",
                   help="fault kinds drawn per training episode, comma-separated, from clean,noisy,failures,lossy,lag")
    p.add_argument("--train-mix", default=None, metavar="MIXTURE",
                   help="train over a mixture of worlds, sizes and faults (agents.world_mix), e.g. generalist_2d; 'list' prints them")
    p.add_argument("--closing-penalty", type=positive_float, default=None, metavar="WEIGHT",
                   help="a training-only reward term on closing speed, horizon 3 steps (agents.closing)")
    p.add_argument("--warm-start", default=None, metavar="SPEC",
                   help="start the network from a PPO policy: pretrained:NAME, ppo:DIR or ppo:DIR@last (agents.warm_start)")
    add_key_value_option(p, "--hp", help="a hyper-parameter, e.g. n_epochs=10 or encoder=deepsets, critic=central")
    add_key_value_option(p, "--override", "-o", help="a WorldConfig field, e.g. w_progress=0.2")
    add_key_value_option(p, "--eval-override", help="a WorldConfig field for evaluation only")
    p.add_argument("--no-progress-bar", action="store_true")
    return p


def _checked(parser: argparse.ArgumentParser, flag: str, check: Any, *values: Any) -> Any:
    """``check(*values)``, its ``ValueError`` turned into argparse's exit naming ``flag``."""
    try:
        return check(*values)
    except ValueError as exc:
        parser.error(f"argument {flag}: {exc}")


def check_args(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, dict[str, Any]]:
    """What the types of :func:`build_parser` cannot check alone, before anything runs or is
    written (exits like argparse); returns the parsed ``--hp``, ``--override`` and
    ``--eval-override`` dicts."""
    parsed = {
        key: parsed_overrides(parser, flag, getattr(args, key))
        for key, flag in (("hp", "--hp"), ("override", "--override"), ("eval_override", "--eval-override"))
    }
    if args.out is not None and Path(args.out).exists() and not Path(args.out).is_dir():
        parser.error(f"argument --out: {args.out!r} exists and is not a directory")
    if args.shield is not None:
        from swarm_env.shield import check_margin

        _checked(parser, "--shield", check_margin, args.shield)
    if args.train_faults is not None:
        from agents.fault_mix import check_fault_kinds

        _checked(parser, "--train-faults", check_fault_kinds, args.scenario, args.train_faults.split(","))
    if args.train_mix is not None:
        from agents.world_mix import get_mixture

        _checked(parser, "--train-mix", get_mixture, args.train_mix)
        if args.train_faults is not None:
            parser.error("argument --train-mix: the mixture draws its own faults; drop --train-faults")
    if args.warm_start is not None:
        from agents.warm_start import checked_warm_start

        if args.resume is not None:
            parser.error("argument --warm-start: a resumed run continues its own model; drop --warm-start")
        if args.algo != "ppo":
            parser.error(f"argument --warm-start: a warm start trains PPO from a PPO policy, got --algo {args.algo}")
        _checked(parser, "--warm-start", checked_warm_start, args.warm_start)
    if args.resume is not None:
        resume = Path(args.resume)
        if not (resume / "config.json").is_file():
            parser.error(f"argument --resume: no config.json in {args.resume!r}: is it a training output directory?")
        if _latest_checkpoint(resume) is None:
            parser.error(f"argument --resume: nothing to resume in {args.resume!r}: no checkpoint and no model.zip")
        return parsed  # the run's config.json wins over the other settings
    try:
        checked_hyperparams(args.algo, parsed["hp"])
    except ImportError as exc:  # the algorithm's package is missing
        parser.error(f"argument --algo: {exc}")
    except (TypeError, ValueError) as exc:
        parser.error(f"argument --hp: {exc}")
    overrides = {**DEFAULT_WORLD_OVERRIDES, **parsed["override"]}
    for flag, fields in (("--override", overrides), ("--eval-override", {**overrides, **parsed["eval_override"]})):
        try:
            make_config(args.scenario, **fields)
        except (ValueError, TypeError) as exc:
            parser.error(f"argument {flag}: {exc}")
    return parsed


def main(argv: list[str] | None = None) -> int:
    """``swarm-env train [--backend sb3]``: train, then print the final held-out evaluation (the
    other backends' command lines: :func:`agents.backends.train_main`)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.recipe is not None:
        return _main_recipe(parser, args)
    if args.train_mix == "list":
        from agents.world_mix import MIXTURES, describe

        print("\n".join(describe(m) for m in MIXTURES.values()))
        return 0
    if args.total_steps is None:
        args.total_steps = 20_000_000
    parsed = check_args(parser, args)
    env_kwargs = {}
    if args.frame is not None:
        env_kwargs["frame"] = args.frame
    if args.action_scale is not None:
        env_kwargs["action_scale"] = args.action_scale
    if args.action_power is not None:
        env_kwargs["action_power"] = args.action_power
    if args.history is not None:
        env_kwargs["history"] = args.history
    if args.shield is not None:
        env_kwargs["shield"] = args.shield
    out = args.out or (args.resume if args.resume else f"runs/{args.algo}")
    from agents.warm_start import WarmStartError

    try:
        final = train(
            args.scenario,
            algo=args.algo,
            total_steps=args.total_steps,
            num_envs=args.num_envs,
            seed=args.seed,
            out=out,
            resume=args.resume,
            hyperparams=parsed["hp"],
            env_kwargs=env_kwargs,
            eval_every=args.eval_every,
            eval_episodes=args.eval_episodes,
            eval_steps=args.eval_steps,
            eval_overrides=parsed["eval_override"],
            checkpoint_every=args.checkpoint_every,
            threads=args.threads,
            progress_bar=not args.no_progress_bar,
            train_faults=args.train_faults.split(",") if args.train_faults else None,
            train_mix=args.train_mix,
            closing_penalty=None if args.closing_penalty is None else {"weight": args.closing_penalty},
            warm_start=args.warm_start,
            **parsed["override"],
        )
    except WarmStartError as exc:  # raised before anything is written
        parser.error(f"argument --warm-start: {exc}")
    print(json.dumps({"out": str(out), "final_evaluation": final}, indent=2))
    return 0


#: the options ``--recipe`` may be given with (the rest is the recipe's)
RECIPE_OPTIONS = ("recipe", "seed", "out", "threads", "total_steps", "no_progress_bar", "backend", "warm_start")


def _main_recipe(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``swarm-env train --recipe NAME``: the recipe's run (:mod:`agents.recipes`)."""
    from agents.warm_start import WarmStartError

    kwargs = recipe_call(parser, args)
    out = args.out or f"runs/{args.recipe}/seed_{args.seed}"
    try:
        final = train(**kwargs, seed=args.seed, out=out, threads=args.threads, progress_bar=not args.no_progress_bar)
    except WarmStartError as exc:  # raised before anything is written
        parser.error(f"argument --warm-start: {exc}")
    print(json.dumps({"out": str(out), "recipe": args.recipe, "final_evaluation": final}, indent=2))
    return 0


def recipe_call(parser: argparse.ArgumentParser, args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of :func:`train` that ``swarm-env train --recipe NAME`` runs (without
    ``seed``, ``out``, ``threads`` and ``progress_bar``): the recipe, with ``--total-steps`` and
    ``--warm-start`` in place of its own; exits like argparse on any other option."""
    from agents.recipes import recipe
    from agents.warm_start import checked_warm_start

    kwargs = _checked(parser, "--recipe", recipe, args.recipe)
    defaults = vars(parser.parse_args([]))
    extra = sorted(k for k, v in vars(args).items() if k not in RECIPE_OPTIONS and v != defaults[k])
    if extra:
        flags = ", ".join("--" + k.replace("_", "-") for k in extra)
        parser.error(f"argument --recipe: {flags} cannot be combined with a recipe (it is the record of the run); "
                     f"only --seed, --out, --threads, --total-steps, --warm-start and --no-progress-bar can")
    if args.total_steps is not None:
        kwargs["total_steps"] = args.total_steps
    if args.warm_start is not None:  # e.g. a base model retrained in place of the shipped one
        if not kwargs.get("warm_start"):
            parser.error(f"argument --warm-start: recipe {args.recipe!r} starts from a random draw; "
                         f"only a recipe with a warm start takes another one")
        _checked(parser, "--warm-start", checked_warm_start, args.warm_start)
        kwargs["warm_start"] = args.warm_start
    return kwargs


def load(run_dir: str | Path, world: Any) -> Any:
    """The policy of the SB3 run in ``run_dir`` (its best model, else its last:
    :func:`agents.policies.load_policy`; its final model, ``last/``, when ``run_dir`` ends in
    ``@last``) for ``world`` (a :class:`~swarm_env.world.World` or anything with its ``layout``)."""
    from agents.policies import load_policy
    from agents.runs import LAST_SUFFIX

    run = str(run_dir)
    if run.endswith(LAST_SUFFIX):
        return load_policy(run.removesuffix(LAST_SUFFIX), world.layout, which="last")
    return load_policy(run_dir, world.layout)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
