"""MAPPO, IPPO and MASAC on BenchMARL: ``swarm-env train --backend benchmarl``.

The ``benchmarl`` backend of the registry (:mod:`agents.backends`): ``build_config``, ``run``,
``load`` and ``main``; BenchMARL and TorchRL are imported only when it trains or loads.

``train_benchmarl("paper_2d_swarm", algo="mappo", total_steps=2_000_000, out="runs/benchmarl")``
runs BenchMARL's ``Experiment`` on the swarm_env task family (:mod:`agents.benchmarl_tasks`, the
native batched TorchRL env underneath) and writes into ``out``:

| file | content |
| --- | --- |
| ``config.json`` | the exact call: scenario, algorithm, seeds, task config, BenchMARL's experiment settings, versions; after the run ``finished`` (steps, seconds, checkpoint, final evaluation) |
| ``experiment/<name>/`` | BenchMARL's own experiment folder: ``config.pkl``, ``checkpoints/checkpoint_<frames>.pt``, its CSV logs |
| ``evaluations.csv`` | the final held-out evaluation (the metrics of :mod:`agents.evaluate` and ``reward``), as the other backends write it |

:func:`load_benchmarl_policy` turns a run directory into a world policy (``act_batch``), which
``swarm-env eval --policies benchmarl:DIR`` loads; ``Experiment.reload_from_file`` on the
checkpoint resumes training with BenchMARL's own API.

## Defaults and why
The SB3 path's task (:mod:`agents.train`, shared through :mod:`agents.runs`): the gradient frame
in 2D, ``action_scale = 8``, its world overrides (``start_jitter = 0.2``, ``max_cycles = 300``,
``w_progress = 0.1``) and held-out evaluation (seeds ``seed + 1_000_000``, the scenario's own ``max_cycles``, ``start_jitter =
0.05``). Its PPO budget per iteration: 8 worlds x 64 steps (12 800 agent-steps), minibatches of
3200 agent-steps, 5 epochs (20 minibatch iterations), learning rate ``3e-4``, ``gamma = 0.99``,
64 x 64 tanh MLPs, one set of parameters shared by every agent, and a Gaussian policy whose
actions the env clips to ``[-1, 1]`` (BenchMARL's default TanhNormal went NaN on this task). BenchMARL counts frames in
env-steps (one frame is one world of ``N`` agents), so ``total_steps`` (agent-steps, as on the
other backends) is divided by ``N``. MAPPO's critic reads the global ``state``; IPPO's each
agent's observation; MASAC uses BenchMARL's off-policy defaults with this batch and a replay
buffer of 10^6 agent-steps (SB3's SAC default), capped at the run's length, since BenchMARL
allocates it up front.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.runs import (
    DEFAULT_ACTION_SCALE,
    DEFAULT_WORLD_OVERRIDES,
    RunConfig,
    add_key_value_option,
    checked_observations,
    common_config,
    evaluate_held_out,
    parsed_overrides,
    set_threads,
    versions,
)
from swarm_env.frames import FRAMES
from swarm_env.scenarios import list_scenarios, make_config

ALGOS = ("mappo", "ippo", "masac")
#: the other backends' task (:data:`agents.runs.DEFAULT_WORLD_OVERRIDES`), ``max_cycles`` as ``max_steps``
DEFAULT_TASK = {
    "max_steps": DEFAULT_WORLD_OVERRIDES["max_cycles"],
    "action_scale": DEFAULT_ACTION_SCALE,
    "overrides": {k: v for k, v in DEFAULT_WORLD_OVERRIDES.items() if k != "max_cycles"},
}
EXPERIMENT_DEFAULTS: dict[str, Any] = {
    "gamma": 0.99,
    "lr": 3e-4,
    "steps_per_batch": 64,  # env-steps of every world per iteration (the SB3 rollout's n_steps)
    "minibatch_agent_steps": 3200,
    "n_minibatch_iters": 20,
    "replay_agent_steps": 1_000_000,  # MASAC's replay buffer (SB3's SAC buffer_size)
}


def task_config(scenario: str, frame: str | None, action_scale: float | None, overrides: Mapping[str, Any]) -> dict:
    """The task config (:class:`agents.benchmarl_tasks.TaskConfig`) of a run: the YAML defaults
    with ``frame``, ``action_scale`` and world ``overrides`` (``max_cycles`` sets ``max_steps``)."""
    cfg = make_config(scenario)
    world = {**DEFAULT_TASK["overrides"], **overrides}
    return {
        "max_steps": int(world.pop("max_cycles", DEFAULT_TASK["max_steps"])),
        "frame": frame or ("gradient" if cfg.dim == 2 else "world"),
        "action_scale": DEFAULT_TASK["action_scale"] if action_scale is None else float(action_scale),
        "overrides": world,
    }


def build_config(
    scenario: str,
    algo: str,
    total_steps: int,
    num_envs: int,
    seed: int,
    frame: str | None = None,
    action_scale: float | None = None,
    eval_episodes: int = 4,
    eval_overrides: Mapping[str, Any] | None = None,
    experiment: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The JSON-able description of a run (what ``config.json`` holds); validates everything
    before anything runs."""
    from agents.benchmarl_tasks import check_task_config

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    if scenario not in list_scenarios():
        raise ValueError(f"unknown scenario {scenario!r}; valid: {', '.join(list_scenarios())}")
    task = check_task_config(scenario, task_config(scenario, frame, action_scale, overrides or {}))
    exp = {**EXPERIMENT_DEFAULTS, **(experiment or {})}
    unknown = sorted(set(exp) - set(EXPERIMENT_DEFAULTS))
    if unknown:
        raise ValueError(f"unknown experiment setting(s) {unknown}; expected: {sorted(EXPERIMENT_DEFAULTS)}")
    n = make_config(scenario).n_agents
    frames_per_batch = int(num_envs) * int(exp["steps_per_batch"])
    iterations = max(1, int(total_steps) // (frames_per_batch * n))
    # the shared protocol (a bad evaluation override fails now); the world overrides live in the task
    trained_on = {**task["overrides"], "max_cycles": task["max_steps"]}
    common = common_config(scenario, seed, trained_on, eval_overrides, eval_episodes, None)
    return {
        "backend": "benchmarl",
        "scenario": scenario,
        "algo": algo,
        "total_steps": int(total_steps),
        "iterations": iterations,
        "num_envs": int(num_envs),
        "seed": common["seed"],
        "task": task,
        "experiment": exp,
        "frames_per_batch": frames_per_batch,
        "eval_episodes": common["eval_episodes"],
        "eval_seed": common["eval_seed"],
        "eval_overrides": common["eval_overrides"],
        "versions": versions("torchrl", "tensordict", "benchmarl"),
    }


def _algorithm(algo: str):
    from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig

    config = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}[algo].get_from_yaml()
    if algo in ("mappo", "ippo"):
        # a Gaussian, as SB3's PPO (the env clips actions to [-1, 1]): with BenchMARL's default
        # TanhNormal the policy saturates on this task, log-probabilities of actions at +-1 become
        # infinite and the weights NaN within 1 M agent-steps (seen here with MAPPO)
        config.use_tanh_normal = False
    return config


def _experiment(config: Mapping[str, Any], folder: Path):
    """BenchMARL's ``Experiment`` of a run config, saving into ``folder``."""
    import torch
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig

    from agents.benchmarl_tasks import task_for

    exp = config["experiment"]
    n = make_config(config["scenario"]).n_agents
    ec = ExperimentConfig.get_from_yaml()
    ec.gamma, ec.lr = exp["gamma"], exp["lr"]
    ec.max_n_iters, ec.max_n_frames = config["iterations"], None
    fpb, envs = config["frames_per_batch"], config["num_envs"]
    ec.on_policy_collected_frames_per_batch = ec.off_policy_collected_frames_per_batch = fpb
    ec.on_policy_n_envs_per_worker = ec.off_policy_n_envs_per_worker = envs
    ec.on_policy_minibatch_size = ec.off_policy_train_batch_size = max(1, exp["minibatch_agent_steps"] // n)
    ec.on_policy_n_minibatch_iters = ec.off_policy_n_optimizer_steps = exp["n_minibatch_iters"]
    # in frames of N agents, and at most the run's frames: the buffer is allocated up front
    ec.off_policy_memory_size = max(fpb, min(exp["replay_agent_steps"] // n, fpb * config["iterations"]))
    ec.evaluation = False  # the held-out evaluation is ours, on the other backends' protocol
    ec.render = False
    ec.loggers = ["csv"]
    ec.create_json = True
    ec.save_folder = str(folder)
    ec.checkpoint_at_end = True
    ec.checkpoint_interval = 0
    ec.share_policy_params = True
    model = MlpConfig(num_cells=[64, 64], activation_class=torch.nn.Tanh, layer_class=torch.nn.Linear)
    task = task_for(config["scenario"]).get_task(config["task"])
    return Experiment(task=task, algorithm_config=_algorithm(config["algo"]), model_config=model,
                      critic_model_config=model, seed=config["seed"], config=ec)


class BenchMARLPolicy:
    """A trained BenchMARL policy as a world policy: ``act_batch(obs (..., N, D)) -> (..., N, dim)``.

    The observation is encoded in the run's frame, the policy's deterministic action (the mode
    of its distribution) decoded into a world-frame velocity, as the TorchRL env does in
    training. Removed agents (all-zero observations) get zero velocity.
    """

    def __init__(self, policy: Any, config: Mapping[str, Any], world_layout: Mapping[str, slice]) -> None:
        self.policy = policy
        self.config = dict(config)
        self.layout = dict(world_layout)
        self.obs_size = max(s.stop for s in self.layout.values())
        self.frame = config["task"]["frame"]
        self.action_scale = float(config["task"]["action_scale"])

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        import torch
        from tensordict import TensorDict
        from torchrl.envs.utils import ExplorationType, set_exploration_type

        from swarm_env.frames import decode_action, encode_observation

        obs = checked_observations(obs, self.obs_size)
        if obs.ndim != 3:
            raise ValueError(f"observations must be (envs, agents, D), got shape {obs.shape}")
        alive = np.any(obs != 0, axis=-1)
        features, normal = encode_observation(obs, self.layout, self.frame, alive)
        td = TensorDict({("agents", "observation"): torch.as_tensor(np.ascontiguousarray(features, np.float32))},
                        batch_size=[obs.shape[0]])
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            actions = self.policy(td).get(("agents", "action")).numpy()
        return decode_action(actions, normal, self.action_scale) * alive[..., None]


def checkpoint_of(directory: str | Path) -> Path:
    """The checkpoint a run directory's ``config.json`` names (raises if there is none)."""
    path = Path(directory) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: is {directory} a BenchMARL training output directory?")
    config = json.loads(path.read_text())
    if config.get("backend") != "benchmarl":
        raise ValueError(f"{directory} is a {config.get('backend', 'sb3')!r} run, not a BenchMARL one")
    ckpt = config.get("finished", {}).get("checkpoint")
    if ckpt is None or not (Path(directory) / ckpt).is_file():
        raise FileNotFoundError(f"no finished checkpoint in {directory}: did its training end?")
    return Path(directory) / ckpt


def load_benchmarl_policy(directory: str | Path, world: Any = None) -> BenchMARLPolicy:
    """The policy trained into ``directory`` by :func:`train_benchmarl`, for ``world`` (a
    :class:`~swarm_env.world.World`; None: the run's scenario). Restored with BenchMARL's
    ``Experiment.reload_from_file``, logging off."""
    from benchmarl.experiment import Experiment

    ckpt = checkpoint_of(directory)
    config = json.loads((Path(directory) / "config.json").read_text())
    experiment = Experiment.reload_from_file(str(ckpt), experiment_patch={"loggers": [], "create_json": False})
    layout = RunConfig.of(config).layout() if world is None else world.layout
    return BenchMARLPolicy(experiment.policy, config, layout)


def train_benchmarl(
    scenario: str = "paper_2d_swarm",
    *,
    algo: str = "mappo",
    total_steps: int = 2_000_000,
    num_envs: int = 8,
    seed: int = 0,
    out: str | Path = "runs/benchmarl",
    frame: str | None = None,
    action_scale: float | None = None,
    eval_episodes: int = 4,
    eval_overrides: Mapping[str, Any] | None = None,
    experiment: Mapping[str, Any] | None = None,
    threads: int = 1,
    **overrides: Any,
) -> dict[str, float]:
    """Train ``algo`` on ``scenario`` for ``total_steps`` agent-steps (see the module docstring);
    returns the final held-out evaluation."""
    config = build_config(scenario, algo, total_steps, num_envs, seed, frame, action_scale, eval_episodes,
                          eval_overrides, experiment, overrides)
    return run(config, out, threads=threads)


def run(config: dict[str, Any], out: str | Path, *, threads: int = 1) -> dict[str, float]:
    """Train the run ``config`` (of :func:`build_config`) into ``out`` with ``threads`` torch and
    numba threads; returns the final held-out evaluation."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"out {str(out)!r} exists and is not a directory")
    (out / "experiment").mkdir(parents=True, exist_ok=True)
    # one torch and numba thread by default: on a small shared machine the world's parallel kernels
    # and torch's pool waiting for a busy core cost more than they gain (docs/guides/frameworks.md, "Threads")
    set_threads(int(threads))
    (out / "config.json").write_text(json.dumps(config, indent=2))
    start = time.perf_counter()
    exp = _experiment(config, out / "experiment")
    exp.run()
    seconds = time.perf_counter() - start
    ckpt = max(Path(exp.folder_name, "checkpoints").glob("checkpoint_*.pt"), key=lambda p: int(p.stem.split("_")[1]))
    final = evaluate_held_out(BenchMARLPolicy(exp.policy, config, RunConfig.of(config).layout()), config)
    n = make_config(config["scenario"]).n_agents
    config["finished"] = {
        "iterations": int(exp.n_iters_performed),
        "steps": int(exp.total_frames) * n,
        "seconds": seconds,
        "agent_steps_per_s": int(exp.total_frames) * n / seconds,
        "checkpoint": str(ckpt.relative_to(out)),
        "final_evaluation": final,
    }
    (out / "config.json").write_text(json.dumps(config, indent=2))
    with open(out / "evaluations.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=["steps", *final])
        writer.writeheader()
        writer.writerow({"steps": config["finished"]["steps"], **final})
    exp.close()
    return final


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``swarm-env train --backend benchmarl``: scenario, algorithm, budget,
    seeds, threads and world overrides."""
    from swarm_env.argtypes import non_negative_int, positive_float, positive_int

    p = argparse.ArgumentParser(prog="swarm-env train --backend benchmarl", description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    p.add_argument("--algo", choices=ALGOS, default="mappo")
    p.add_argument("--total-steps", type=positive_int, default=2_000_000, help="agent-steps in all")
    p.add_argument("--num-envs", type=positive_int, default=8, help="worlds in the TorchRL env's batch")
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument("--out", default=None, help="output directory (default runs/benchmarl-<algo>)")
    p.add_argument("--eval-episodes", type=positive_int, default=4)
    p.add_argument("--frame", choices=FRAMES, default=None)
    p.add_argument("--action-scale", type=positive_float, default=None)
    p.add_argument("--threads", type=positive_int, default=1, help="torch and numba threads (1: see docs/guides/frameworks.md)")
    add_key_value_option(p, "--hp", help=f"an experiment setting, of {', '.join(EXPERIMENT_DEFAULTS)}")
    add_key_value_option(p, "--override", "-o", help="a WorldConfig field, e.g. w_progress=0.2")
    add_key_value_option(p, "--eval-override", help="a WorldConfig field for evaluation only")
    return p


def main(argv: list[str] | None = None) -> int:
    """``swarm-env train --backend benchmarl``: train, then print the final held-out evaluation."""
    parser = build_parser()
    args = parser.parse_args(argv)
    parsed = {
        key: parsed_overrides(parser, flag, getattr(args, key))
        for key, flag in (("hp", "--hp"), ("override", "--override"), ("eval_override", "--eval-override"))
    }
    out = args.out or f"runs/benchmarl-{args.algo}"
    try:  # every setting is checked before anything is written
        build_config(args.scenario, args.algo, args.total_steps, args.num_envs, args.seed, args.frame,
                     args.action_scale, args.eval_episodes, parsed["eval_override"], parsed["hp"], parsed["override"])
    except (ValueError, TypeError) as exc:
        parser.error(str(exc))
    final = train_benchmarl(
        args.scenario, algo=args.algo, total_steps=args.total_steps, num_envs=args.num_envs, seed=args.seed,
        out=out, frame=args.frame, action_scale=args.action_scale, eval_episodes=args.eval_episodes,
        eval_overrides=parsed["eval_override"], experiment=parsed["hp"], threads=args.threads, **parsed["override"],
    )
    print(json.dumps({"out": str(out), "final_evaluation": final}, indent=2))
    return 0


def load(run_dir: str | Path, world: Any = None) -> BenchMARLPolicy:
    """The backend interface's ``load`` (:class:`agents.backends.Backend`): :func:`load_benchmarl_policy`."""
    return load_benchmarl_policy(run_dir, world)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
