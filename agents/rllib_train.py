"""PPO on Ray RLlib with one policy shared by every agent: ``swarm-env train --backend rllib``.

The ``rllib`` backend of the registry (:mod:`agents.backends`): ``build_config``, ``run``,
``load`` and ``main``; Ray is imported only when it trains or loads.

``train_rllib("paper_2d_swarm", total_steps=2_000_000, num_env_runners=2, seed=0, out="runs/rllib")``
trains RLlib's PPO (new API stack: ``EnvRunner``, ``RLModule``, ``Learner``) on
:class:`agents.rllib_env.BoundaryMultiAgentEnv`, every agent mapped to the one module ``"shared"``
(parameter sharing, as on the SB3 path), and writes into ``out``:

| file | content |
| --- | --- |
| ``config.json`` | the exact call: scenario, seeds, frame, world overrides, hyper-parameters, Ray resources, versions; after the run ``finished`` |
| ``checkpoint/`` | the final ``Algorithm`` checkpoint (``algo.save_to_path``; ``Algorithm.from_checkpoint`` resumes it) |
| ``progress.csv`` | one row per training iteration: agent- and env-steps (lifetime), mean episode return (summed over agents), seconds and agent-steps per second of the iteration (sampling and update) |
| ``evaluations.csv`` | every held-out evaluation (the metrics of :mod:`agents.evaluate` and ``reward``), as the SB3 path writes it |

Step counts are agent-steps, as on the SB3 path, so the same ``total_steps`` is the same budget
for both backends. One training batch is ``train_batch_size / N`` env-steps of the ``N``-agent
swarm (``count_steps_by="env_steps"``, see below), i.e. ``train_batch_size`` agent-steps, fewer
when agents have been removed. The held-out evaluation is the SB3 path's:
:func:`agents.runs.evaluate_held_out` on seeds ``seed + 1_000_000`` of the scenario's full length,
scored by the mean reward per living agent-step.

:func:`load_rllib_policy` turns a run directory into a world policy (``act_batch`` and the
dict-to-dict ``__call__``), which is what ``swarm-env eval --policies rllib:DIR`` loads.

## Defaults and why
The SB3 path's (see :mod:`agents.train`; shared through :mod:`agents.runs` so the backends stay in step): its frame and
action scale (``default_env_kwargs``: the gradient frame in 2D), its world overrides
(``DEFAULT_WORLD_OVERRIDES``) and evaluation overrides (``DEFAULT_EVAL_OVERRIDES``); PPO with ``gamma = 0.99``, ``lambda = 0.95``,
``clip = 0.2``, 5 epochs of 3200-sample minibatches, learning rate ``3e-4``, gradient clip 0.5, a
64 x 64 tanh MLP for the policy and the value function (not shared). One training batch is 12 800
agent-steps, the SB3 rollout of 8 worlds x 25 agents x 64 steps. Unlike the SB3 path there is no
observation normalisation (the gradient-frame features are of order one) and no best-checkpoint
selection: the final checkpoint is kept and every evaluation is logged; the learning rate is
constant (SB3's decays linearly).

## RLlib 2.61 quirks met here
- ``count_steps_by="agent_steps"`` crashes (``int(NaN)`` in ``synchronous_parallel_sample``) once
  an agent has left mid-episode, so batches are asked for in env-steps.
- PPO's config check compares ``minibatch_size`` (rows of the module: agent-steps) with the batch
  in env-steps; :func:`ppo_config` validates with an admissible size, then sets the real one (RLlib
  logs the comparison once as a warning).
- ``MultiAgentEpisode`` declares an episode *terminated* when every agent is done and at least one
  was terminated, and marks every agent terminated with it: at ``max_cycles`` the survivors of an
  episode that lost an agent are not bootstrapped (the adapter reports them truncated; RLlib's
  maintainers call this mixed case undefined). Episodes without removals are truncated properly.

## Resources
``num_env_runners = 0`` samples in the driver; ``K > 0`` starts ``K`` remote ``EnvRunner`` actors
(one CPU each) that Ray places on any node of the cluster, each stepping
``num_envs_per_env_runner`` copies of the env. The learner runs in the driver. With
``RAY_ADDRESS`` set (or ``ray_address``) the run joins that cluster; otherwise a local Ray is
started with ``num_cpus`` CPUs and stopped at the end.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.runs import (
    RunConfig,
    add_key_value_option,
    append_row,
    checked_observations,
    common_config,
    default_env_kwargs,
    evaluate_held_out,
    jsonable,
    parsed_overrides,
    restored,
    set_threads,
    versions,
    world_overrides,
)
from baselines.policies import BatchPolicy
from swarm_env.frames import FRAMES

POLICY_ID = "shared"
CHECKPOINT_DIR = "checkpoint"
#: PPO hyper-parameters (RLlib's names); ``train_batch_size`` and ``minibatch_size`` in agent-steps
#: (the batch is asked for as ``train_batch_size / n_agents`` env-steps, see the module docstring).
RLLIB_PPO_DEFAULTS: dict[str, Any] = {
    "lr": 3e-4,
    "gamma": 0.99,
    "lambda_": 0.95,
    "clip_param": 0.2,
    "entropy_coeff": 0.0,
    "vf_loss_coeff": 0.5,
    "grad_clip": 0.5,
    "train_batch_size": 12_800,
    "minibatch_size": 3200,
    "num_epochs": 5,
    "fcnet_hiddens": [64, 64],
    "fcnet_activation": "tanh",
}
_MODEL_KEYS = ("fcnet_hiddens", "fcnet_activation")


def policy_mapping_fn(agent_id: Any, episode: Any = None, **kwargs: Any) -> str:
    """Every agent acts with the one shared module."""
    return POLICY_ID


# ---------------------------------------------------------------------------- configuration
def build_config(
    scenario: str,
    total_steps: int | None,
    iterations: int | None,
    num_env_runners: int,
    seed: int,
    *,
    num_envs_per_env_runner: int = 1,
    hyperparams: Mapping[str, Any] | None = None,
    frame: str | None = None,
    action_scale: float | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 4,
    eval_steps: int | None = None,
    eval_overrides: Mapping[str, Any] | None = None,
    world_overrides: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON-able description of a run (what ``config.json`` holds); validates everything."""
    if total_steps is None and iterations is None:
        raise ValueError("give total_steps (agent-steps) or iterations (or both: the first reached stops)")
    if num_env_runners < 0 or num_envs_per_env_runner < 1:
        raise ValueError(
            f"num_env_runners must be >= 0 and num_envs_per_env_runner >= 1, got {num_env_runners}, {num_envs_per_env_runner}"
        )
    common = common_config(scenario, seed, world_overrides, eval_overrides, eval_episodes, eval_steps)
    hp = dict(RLLIB_PPO_DEFAULTS)
    unknown = sorted(set(hyperparams or {}) - set(hp))
    if unknown:
        raise TypeError(f"unknown hyper-parameter(s) {unknown}; valid: {sorted(hp)}")
    hp.update(hyperparams or {})
    env_kwargs = default_env_kwargs(scenario, restored(common["world_overrides"]))
    if frame is not None:
        env_kwargs["frame"] = frame
    if action_scale is not None:
        env_kwargs["action_scale"] = float(action_scale)
    return {
        "backend": "rllib",
        "algo": "ppo",
        "scenario": scenario,
        "total_steps": None if total_steps is None else int(total_steps),
        "iterations": None if iterations is None else int(iterations),
        "num_env_runners": int(num_env_runners),
        "num_envs_per_env_runner": int(num_envs_per_env_runner),
        "seed": common["seed"],
        "eval_seed": common["eval_seed"],
        "env_kwargs": env_kwargs,
        "world_overrides": common["world_overrides"],
        "world_config": common["world_config"],
        "hyperparams": hp,
        "eval_every": None if eval_every is None else int(eval_every),
        "eval_episodes": common["eval_episodes"],
        "eval_steps": common["eval_steps"],
        "eval_overrides": common["eval_overrides"],
        "policy_id": POLICY_ID,
        "versions": versions("ray"),
    }


def env_config_of(config: Mapping[str, Any]) -> dict[str, Any]:
    """The ``env_config`` of :class:`agents.rllib_env.BoundaryMultiAgentEnv` for a run config."""
    return {
        "scenario": config["scenario"],
        "overrides": world_overrides(config),
        "frame": config["env_kwargs"]["frame"],
        "action_scale": config["env_kwargs"]["action_scale"],
    }


def ppo_config(config: Mapping[str, Any]):
    """RLlib's ``PPOConfig`` for a run config (validated): one shared module, batches of
    ``train_batch_size / n_agents`` env-steps, minibatches of ``minibatch_size`` agent-steps."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from agents.rllib_env import ENV_NAME, register

    register()
    hp = dict(config["hyperparams"])
    model = DefaultModelConfig(**{k: hp.pop(k) for k in _MODEL_KEYS}, vf_share_layers=False)
    # RLlib 2.61 crashes counting agent-steps once an agent has left mid-episode (its per-agent
    # count is NaN in `synchronous_parallel_sample`), so the batch is asked for in env-steps:
    # train_batch_size agent-steps of N agents, fewer when agents have been removed.
    batch = -(-int(hp.pop("train_batch_size")) // int(config["world_config"]["n_agents"]))
    minibatch = int(hp.pop("minibatch_size"))
    algo_config = (
        PPOConfig()
        .environment(ENV_NAME, env_config=env_config_of(config))
        .env_runners(
            num_env_runners=config["num_env_runners"],
            num_envs_per_env_runner=config["num_envs_per_env_runner"],
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .multi_agent(policies={POLICY_ID}, policy_mapping_fn=policy_mapping_fn, count_steps_by="env_steps")
        .rl_module(model_config=model)
        .training(train_batch_size_per_learner=batch, minibatch_size=min(minibatch, batch), **hp)
        .debugging(seed=config["seed"], log_level="ERROR")
    )
    algo_config.validate()
    # The learner cuts minibatches in rows of the module (agent-steps), but PPO's check compares
    # minibatch_size with the batch in env-steps: validate everything first with a size the check
    # admits, then set the real one with validation off (it has passed).
    algo_config.experimental(_validate_config=False)
    algo_config.training(minibatch_size=minibatch)
    return algo_config


# ---------------------------------------------------------------------------- the policy
class RLlibPolicy(BatchPolicy):
    """A trained RLlib ``RLModule`` as a world policy (the interface of the scripted baselines).

    ``act_batch`` encodes the world observation in the run's frame, takes the module's
    deterministic action (``forward_inference``, the mean of its Gaussian) and turns it into a
    world-frame velocity, exactly as :class:`agents.rllib_env.BoundaryMultiAgentEnv` did in
    training. Dead agents (all-zero observations) get zero velocity.
    """

    def __init__(
        self, module: Any, world_layout: Mapping[str, slice], *, frame: str | None, action_scale: float
    ) -> None:
        self.module = module
        self.layout = dict(world_layout)
        self.obs_size = max(s.stop for s in self.layout.values())
        self.frame = frame
        self.action_scale = float(action_scale)

    def _module_actions(self, features: np.ndarray) -> np.ndarray:
        import torch
        from ray.rllib.core.columns import Columns

        with torch.no_grad():
            out = self.module.forward_inference({Columns.OBS: torch.from_numpy(features)})
            dist = self.module.get_inference_action_dist_cls().from_logits(out[Columns.ACTION_DIST_INPUTS])
            return dist.to_deterministic().sample().numpy()

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        """World observations ``(..., D)`` -> world-frame velocities ``(..., dim)``."""
        from swarm_env.frames import decode_action, encode_observation

        obs = checked_observations(obs, self.obs_size)
        alive = np.any(obs != 0, axis=-1)
        if self.frame is None:
            features, normal = obs, None
        else:
            features, normal = encode_observation(obs, self.layout, self.frame, alive)
        flat = np.ascontiguousarray(features.reshape(-1, features.shape[-1]), dtype=np.float32)
        actions = self._module_actions(flat).reshape(obs.shape[:-1] + (-1,))
        if self.frame is None:
            velocity = actions.astype(np.float64)
        else:
            velocity = decode_action(actions, normal, self.action_scale)
        return velocity * alive[..., None]


def _world_layout(env: Any, config: Mapping[str, Any]) -> dict[str, slice]:
    """The world's observation layout of a World, ParallelEnv or RLlib env (or, with None, of the
    run's own scenario)."""
    if env is None:
        return RunConfig.of(config).layout()
    for attr in ("world_layout", "layout", "obs_layout"):  # RLlib env, World, ParallelEnv
        if hasattr(env, attr):
            return dict(getattr(env, attr))
    raise TypeError(f"cannot find an observation layout on {type(env).__name__}: pass a World or a ParallelEnv")


def module_path(directory: str | Path) -> Path:
    """Where the shared ``RLModule`` sits inside a run's checkpoint, as an absolute path (Ray
    reads a relative one as a URI without a scheme and fails)."""
    return Path(directory).resolve() / CHECKPOINT_DIR / "learner_group" / "learner" / "rl_module" / POLICY_ID


def load_rllib_policy(directory: str | Path, env: Any = None) -> RLlibPolicy:
    """The policy trained into ``directory`` by :func:`train_rllib`, for ``env`` (a
    :class:`~swarm_env.world.World`, a ParallelEnv or the RLlib env; None: the run's scenario).

    Only the ``RLModule`` is restored (``RLModule.from_checkpoint``), no Ray cluster is needed."""
    from ray.rllib.core.rl_module.rl_module import RLModule

    path = Path(directory) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: is {directory} an RLlib training output directory?")
    config = json.loads(path.read_text())
    if not module_path(directory).is_dir():
        raise FileNotFoundError(f"no RLModule checkpoint at {module_path(directory)}")
    module = RLModule.from_checkpoint(str(module_path(directory)))
    kwargs = config["env_kwargs"]
    return RLlibPolicy(module, _world_layout(env, config), frame=kwargs["frame"], action_scale=kwargs["action_scale"])


def _lifetime(results: Mapping[str, Any], key: str) -> int:
    """A lifetime counter of the env runners' results (a number, or a per-agent dict summed)."""
    value = results.get("env_runners", {}).get(key, 0)
    values = list(value.values()) if isinstance(value, Mapping) else [value]
    return int(sum(float(v) for v in values if v is not None and np.isfinite(float(v))))


# ---------------------------------------------------------------------------- the run
def train_rllib(
    scenario: str = "paper_2d_swarm",
    total_steps: int | None = None,
    iterations: int | None = None,
    num_env_runners: int = 0,
    seed: int = 0,
    out: str | Path | None = None,
    *,
    num_envs_per_env_runner: int = 1,
    hyperparams: Mapping[str, Any] | None = None,
    frame: str | None = None,
    action_scale: float | None = None,
    eval_every: int | None = None,
    eval_episodes: int = 4,
    eval_steps: int | None = None,
    eval_overrides: Mapping[str, Any] | None = None,
    ray_address: str | None = None,
    num_cpus: int | None = None,
    threads: int = 1,
    verbose: bool = True,
    **overrides: Any,
) -> dict[str, Any]:
    """Train PPO with one shared policy on ``scenario``; returns the final held-out evaluation
    (see the module docstring for the files written into ``out``).

    Args:
        scenario: a scenario name.
        total_steps: agent-steps in all; ``iterations``: training iterations (one batch of
            ``train_batch_size`` agent-steps each). Give one or both: the first reached stops.
        num_env_runners: remote sampling actors (0: sample in the driver).
        seed: seeds the module, the env runners and (``+ 1_000_000``) the evaluation.
        out: the output directory (created; default ``runs/rllib``).
        num_envs_per_env_runner: env copies each runner steps.
        hyperparams: overrides of :data:`RLLIB_PPO_DEFAULTS`.
        frame, action_scale: the observation/action encoding (default: the SB3 path's).
        eval_every: held-out evaluation every this many agent-steps (None: only at the end).
        eval_episodes, eval_steps: episodes and steps of each evaluation.
        eval_overrides: WorldConfig fields for evaluation only (on top of the SB3 path's
            ``DEFAULT_EVAL_OVERRIDES``).
        ray_address: a cluster to join (default ``RAY_ADDRESS``, else a local Ray).
        num_cpus: CPUs of a local Ray (default: all).
        threads: torch and numba threads in the driver (the learner; with 0 runners also the env);
            remote runners get ``NUMBA_NUM_THREADS=1`` (one CPU each).
        verbose: print one line per iteration.
        **overrides: WorldConfig fields (on top of the SB3 path's ``DEFAULT_WORLD_OVERRIDES``).
    """
    set_threads(threads)  # before anything runs, as the run itself does
    config = build_config(
        scenario,
        total_steps,
        iterations,
        num_env_runners,
        seed,
        num_envs_per_env_runner=num_envs_per_env_runner,
        hyperparams=hyperparams,
        frame=frame,
        action_scale=action_scale,
        eval_every=eval_every,
        eval_episodes=eval_episodes,
        eval_steps=eval_steps,
        eval_overrides=eval_overrides,
        world_overrides=overrides,
    )
    out = Path("runs/rllib" if out is None else out)
    return run(config, out, ray_address=ray_address, num_cpus=num_cpus, threads=threads, verbose=verbose)


def run(
    config: dict[str, Any],
    out: str | Path,
    *,
    ray_address: str | None = None,
    num_cpus: int | None = None,
    threads: int = 1,
    verbose: bool = True,
) -> dict[str, Any]:
    """Train the run ``config`` (of :func:`build_config`) into ``out`` (see :func:`train_rllib`
    for the options); returns the final held-out evaluation."""
    import ray

    set_threads(threads)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("progress.csv", "evaluations.csv"):  # a fresh run: no rows of an earlier one
        (out / stale).unlink(missing_ok=True)
    (out / "config.json").write_text(json.dumps(config, indent=2))
    started_ray = not ray.is_initialized()
    if started_ray:
        address = ray_address or os.environ.get("RAY_ADDRESS")
        init_kwargs: dict[str, Any] = {
            "include_dashboard": False,
            "log_to_driver": verbose,
            # one CPU per runner: the world's numba kernels must not spawn a thread per core
            "runtime_env": {"env_vars": {"NUMBA_NUM_THREADS": "1"}},
        }
        if address:
            init_kwargs["address"] = address
        else:
            init_kwargs["num_cpus"] = num_cpus
        ray.init(**init_kwargs)
    algo = ppo_config(config).build_algo()
    try:
        agent_steps, iteration, last_eval = 0, 0, 0
        clock = time.perf_counter()
        while True:
            result = algo.train()
            iteration += 1
            now = time.perf_counter()
            previous, agent_steps = agent_steps, _lifetime(result, "num_agent_steps_sampled_lifetime")
            row = {
                "iteration": iteration,
                "agent_steps": agent_steps,
                "env_steps": _lifetime(result, "num_env_steps_sampled_lifetime"),
                "episode_return_mean": result.get("env_runners", {}).get("episode_return_mean", float("nan")),
                "seconds": round(now - clock, 3),
                "agent_steps_per_s": round((agent_steps - previous) / max(now - clock, 1e-9), 1),
            }
            clock = now
            append_row(out / "progress.csv", row)
            if verbose:
                print(json.dumps(jsonable(row)), flush=True)
            done = (config["total_steps"] is not None and agent_steps >= config["total_steps"]) or (
                config["iterations"] is not None and iteration >= config["iterations"]
            )
            if config["eval_every"] and agent_steps - last_eval >= config["eval_every"] and not done:
                last_eval = agent_steps
                policy = RLlibPolicy(algo.get_module(POLICY_ID), _world_layout(None, config), **_policy_kwargs(config))
                figures = evaluate_held_out(policy, config)
                append_row(
                    out / "evaluations.csv", {"steps": agent_steps, "wall_time": round(time.time(), 1), **figures}
                )
            if done:
                break
        algo.save_to_path(str((out / CHECKPOINT_DIR).resolve()))
        seconds = sum(float(r["seconds"]) for r in csv.DictReader(open(out / "progress.csv")))
    finally:
        algo.stop()
        if started_ray:
            ray.shutdown()
    final = evaluate_held_out(load_rllib_policy(out), config)
    append_row(out / "evaluations.csv", {"steps": agent_steps, "wall_time": round(time.time(), 1), **final})
    config["finished"] = {
        "iterations": iteration,
        "steps": agent_steps,
        "seconds": round(seconds, 1),
        "agent_steps_per_second": round(agent_steps / seconds, 1) if seconds > 0 else None,
        "final_evaluation": jsonable(final),
    }
    (out / "config.json").write_text(json.dumps(config, indent=2))
    return final


def _policy_kwargs(config: Mapping[str, Any]) -> dict[str, Any]:
    return {"frame": config["env_kwargs"]["frame"], "action_scale": config["env_kwargs"]["action_scale"]}


# ---------------------------------------------------------------------------- command line
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``swarm-env train --backend rllib``: scenario, budget, seeds, the
    Ray cluster's resources and world overrides."""
    from swarm_env.argtypes import non_negative_int, positive_float, positive_int
    from swarm_env.scenarios import list_scenarios

    p = argparse.ArgumentParser(
        prog="swarm-env train --backend rllib", description="Train PPO with a policy shared by all agents (Ray RLlib)."
    )
    p.add_argument("--backend", choices=("rllib",), default="rllib", help=argparse.SUPPRESS)
    p.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    p.add_argument("--total-steps", type=positive_int, default=None, help="agent-steps in all")
    p.add_argument(
        "--iterations", type=positive_int, default=None, help="training iterations (default: until --total-steps)"
    )
    p.add_argument(
        "--num-env-runners",
        type=non_negative_int,
        default=0,
        help="remote sampling actors, one CPU each (0: in the driver)",
    )
    p.add_argument("--num-envs-per-env-runner", type=positive_int, default=1)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--out", default="runs/rllib")
    p.add_argument(
        "--eval-every", type=positive_int, default=None, help="held-out evaluation every this many agent-steps"
    )
    p.add_argument("--eval-episodes", type=positive_int, default=4)
    p.add_argument("--eval-steps", type=positive_int, default=None, help="steps per evaluation episode")
    add_key_value_option(p, "--eval-override", help="a WorldConfig field for evaluation only")
    p.add_argument("--frame", choices=FRAMES, default=None)
    p.add_argument("--action-scale", type=positive_float, default=None)
    p.add_argument("--ray-address", default=None, help="cluster to join (default: $RAY_ADDRESS, else a local Ray)")
    p.add_argument("--num-cpus", type=positive_int, default=None, help="CPUs of a local Ray (default: all)")
    p.add_argument("--threads", type=positive_int, default=1)
    add_key_value_option(p, "--hp", help="a hyper-parameter, e.g. num_epochs=10")
    add_key_value_option(p, "--override", "-o", help="a WorldConfig field, e.g. n_agents=10")
    p.add_argument("--quiet", action="store_true")
    return p


def main(argv: list[str] | None = None) -> int:
    """``swarm-env train --backend rllib``: train, then print the final held-out evaluation."""
    import sys

    parser = build_parser()
    args = parser.parse_args(argv)
    hp = parsed_overrides(parser, "--hp", args.hp)
    eval_overrides = parsed_overrides(parser, "--eval-override", args.eval_override)
    overrides = parsed_overrides(parser, "--override", args.override)
    try:
        import ray.rllib  # noqa: F401
    except ImportError:
        print('swarm-env train --backend rllib needs Ray RLlib: pip install -e ".[rllib]"', file=sys.stderr)
        return 2
    total = args.total_steps
    if total is None and args.iterations is None:
        total = 20_000_000
    final = train_rllib(
        args.scenario,
        total_steps=total,
        iterations=args.iterations,
        num_env_runners=args.num_env_runners,
        seed=args.seed,
        out=args.out,
        num_envs_per_env_runner=args.num_envs_per_env_runner,
        hyperparams=hp,
        frame=args.frame,
        action_scale=args.action_scale,
        eval_every=args.eval_every,
        eval_episodes=args.eval_episodes,
        eval_steps=args.eval_steps,
        eval_overrides=eval_overrides,
        ray_address=args.ray_address,
        num_cpus=args.num_cpus,
        threads=args.threads,
        verbose=not args.quiet,
        **overrides,
    )
    print(json.dumps({"out": str(args.out), "final_evaluation": jsonable(final)}, indent=2))
    return 0


def load(run_dir: str | Path, world: Any = None) -> RLlibPolicy:
    """The backend interface's ``load`` (:class:`agents.backends.Backend`): :func:`load_rllib_policy`."""
    return load_rllib_policy(run_dir, world)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
