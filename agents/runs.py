"""What every training backend shares: the run config, the overrides, the held-out evaluation and
the best-checkpoint rule (the backends themselves are in the registry, :mod:`agents.backends`).

| piece | here |
| --- | --- |
| the task's defaults | :data:`DEFAULT_WORLD_OVERRIDES` (training), :data:`DEFAULT_EVAL_OVERRIDES`, :data:`EVAL_SEED_OFFSET`, :func:`default_env_kwargs` |
| the run config | :func:`common_config` (the keys every backend's ``config.json`` holds, validated), :class:`RunConfig` (any backend's ``config.json`` read back), :func:`run_config` |
| overrides | ``KEY=VALUE`` options: :func:`add_key_value_option`, :func:`parse_overrides`, :func:`parsed_overrides`; saved ones read back with :func:`world_overrides` |
| held-out evaluation | :func:`evaluate_held_out` (seeds ``seed + 1_000_000``, the scenario's own ``max_cycles``, :data:`DEFAULT_EVAL_OVERRIDES`), scored by :class:`RewardProbe` |
| best checkpoint | :func:`is_better` on :data:`SELECTION_SCORE`; :func:`append_row` writes ``evaluations.csv`` |
| the rest | :func:`checked_observations` (every learned policy's ``act_batch``), :func:`set_threads`, :func:`check_count`, :func:`jsonable`, :func:`versions` |

Imports no backend's framework (nor torch, until :func:`set_threads`) and, of :mod:`agents`, only
:mod:`agents.metrics`.
"""

from __future__ import annotations

import argparse
import csv
import json
import platform
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.metrics import rollout, summarise
from swarm_env.config import WorldConfig, check_seed, is_int
from swarm_env.scenarios import make_config

EVAL_SEED_OFFSET = 1_000_000
DEFAULT_WORLD_OVERRIDES: dict[str, Any] = {"start_jitter": 0.2, "max_cycles": 300, "w_progress": 0.1}
DEFAULT_EVAL_OVERRIDES: dict[str, Any] = {"start_jitter": 0.05}
DEFAULT_ACTION_SCALE = 8.0
#: the figure of a held-out evaluation a best checkpoint is chosen by (higher is better)
SELECTION_SCORE = "reward"


# ---------------------------------------------------------------------------- small shared pieces
#: ``ppo:DIR@last``: an SB3 run's final model (``DIR/last``) rather than its best checkpoint
LAST_SUFFIX = "@last"


def set_threads(threads: int) -> None:
    """Limit torch and numba (the world's kernels) to ``threads`` threads.

    On a small shared machine the world's parallel kernels and torch's threads contend for the
    same cores; one thread each is fastest there (measured: 27 ms per 8 x 25 step with numba on 2
    threads under load, 0.3 ms on 1).
    """
    import torch

    check_count("threads", threads)
    torch.set_num_threads(threads)
    try:
        import numba
    except ImportError:  # the world falls back to numpy
        return
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def check_count(name: str, value: Any) -> None:
    """Raise ``ValueError`` unless ``value`` is an int >= 1."""
    if not (is_int(value) and value >= 1):
        raise ValueError(f"{name} must be a positive int, got {value!r}")


def jsonable(value: Any) -> Any:
    """``value`` as plain JSON data (anything unknown becomes its ``str``)."""
    return json.loads(json.dumps(value, default=str))


def versions(*packages: str) -> dict[str, str]:
    """Python's version and those of numpy, torch, gymnasium and ``packages`` (recorded in a run's config)."""
    from importlib.metadata import version

    names = ("numpy", "torch", "gymnasium") + (packages or ("stable_baselines3",))
    return {"python": platform.python_version(), **{n: version(n) for n in names}}


def default_env_kwargs(scenario: str, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """``frame`` and ``action_scale`` for the scenario (the gradient frame in 2D)."""
    dim = make_config(scenario, **overrides).dim
    return {"frame": "gradient" if dim == 2 else "world", "action_scale": DEFAULT_ACTION_SCALE}


def checked_observations(obs: np.ndarray, obs_size: int) -> np.ndarray:
    """World observations ``(..., obs_size)`` as float32, or ``ValueError`` naming what is wrong
    (size, dtype, the first NaN or infinity): the check of every learned policy's ``act_batch``."""
    obs = np.asarray(obs)
    if obs.ndim == 0 or obs.shape[-1] != obs_size:
        raise ValueError(f"observations must end in size {obs_size} (the env's layout), got shape {obs.shape}")
    if obs.dtype.kind not in "iuf":
        raise ValueError(f"observations must be real numbers, got dtype {obs.dtype}")
    obs = obs.astype(np.float32)
    bad = ~np.isfinite(obs)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"observations must be finite, got {int(bad.sum())} NaN or infinite value(s) of {obs.size} "
            f"(first at index {where}, value {obs[where]})"
        )
    return obs


# ---------------------------------------------------------------------------- overrides
def add_key_value_option(parser: argparse.ArgumentParser, *flags: str, help: str) -> None:
    """A repeatable ``KEY=VALUE`` option (read back with :func:`parse_overrides`)."""
    parser.add_argument(*flags, action="append", default=[], metavar="KEY=VALUE", help=help)


def parse_overrides(items: Sequence[str]) -> dict[str, Any]:
    """``["start_jitter=0.05", "max_cycles=300"]`` -> dict; values are read as JSON when they
    parse (numbers, booleans, lists), else kept as strings."""
    result: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ValueError(f"an override must look like key=value, got {item!r}")
        try:
            result[key] = json.loads(raw)
        except json.JSONDecodeError:
            result[key] = raw
        if isinstance(result[key], list):
            result[key] = tuple(tuple(x) if isinstance(x, list) else x for x in result[key])
    return result


def parsed_overrides(parser: argparse.ArgumentParser, flag: str, items: Sequence[str]) -> dict[str, Any]:
    """:func:`parse_overrides` of a ``KEY=VALUE`` option; a malformed item exits like argparse."""
    try:
        return parse_overrides(items)
    except ValueError as exc:
        parser.error(f"argument {flag}: {exc}")


def restored(overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Saved (JSON) overrides with their lists turned back into tuples."""
    out = {}
    for k, v in overrides.items():
        out[k] = tuple(tuple(x) if isinstance(x, list) else x for x in v) if isinstance(v, list) else v
    return out


def world_overrides(config: Mapping[str, Any], key: str = "world_overrides") -> dict[str, Any]:
    """The world overrides of a saved config (``key``: or ``"eval_overrides"``), with JSON lists
    turned back into tuples."""
    return restored(config.get(key, {}))


# ---------------------------------------------------------------------------- the run config
def common_config(
    scenario: str,
    seed: int,
    overrides: Mapping[str, Any] | None,
    eval_overrides: Mapping[str, Any] | None,
    eval_episodes: int,
    eval_steps: int | None,
) -> dict[str, Any]:
    """The keys every backend's ``config.json`` holds, validated now: the scenario, the seeds,
    the world overrides (on top of :data:`DEFAULT_WORLD_OVERRIDES`) and the world they give, and
    the evaluation protocol (overrides on top of :data:`DEFAULT_EVAL_OVERRIDES`)."""
    check_seed(seed, optional=False)
    check_count("eval_episodes", eval_episodes)
    if eval_steps is not None:
        check_count("eval_steps", eval_steps)
    world_fields = {**DEFAULT_WORLD_OVERRIDES, **dict(overrides or {})}
    world = make_config(scenario, **world_fields)  # validates the scenario and keywords now
    held_out = {**DEFAULT_EVAL_OVERRIDES, **dict(eval_overrides or {})}
    make_config(scenario, **{**world_fields, **held_out})
    return {
        "scenario": scenario,
        "seed": int(seed),
        "eval_seed": int(seed) + EVAL_SEED_OFFSET,
        "world_overrides": jsonable(world_fields),
        "world_config": jsonable(world.flat()),
        "eval_episodes": int(eval_episodes),
        "eval_steps": None if eval_steps is None else int(eval_steps),
        "eval_overrides": jsonable(held_out),
    }


def run_config(directory: str | Path) -> dict[str, Any]:
    """The ``config.json`` a training backend wrote into ``directory``."""
    path = Path(directory) / "config.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: is {directory} a training output directory?")
    return json.loads(path.read_text())


@dataclass(frozen=True)
class RunConfig:
    """What any backend's ``config.json`` says in common: the scenario and the world trained on,
    the seeds, the budget (agent-steps; None for an RLlib run bounded by iterations only), the
    encoding, and the held-out evaluation protocol. BenchMARL runs keep the world
    overrides and the encoding in their ``task``; the others at the top level."""

    backend: str
    algo: str
    scenario: str
    seed: int
    total_steps: int | None
    world_overrides: dict[str, Any]
    frame: str | None
    action_scale: float
    eval_seed: int
    eval_episodes: int
    eval_steps: int | None
    eval_overrides: dict[str, Any]

    @classmethod
    def of(cls, config: Mapping[str, Any]) -> RunConfig:
        task = config.get("task")
        encoding = task if task is not None else config["env_kwargs"]
        return cls(
            backend=config.get("backend", "sb3"),
            algo=config.get("algo", "ppo"),
            scenario=config["scenario"],
            seed=int(config["seed"]),
            total_steps=config.get("total_steps"),
            world_overrides=restored(task["overrides"]) if task is not None else world_overrides(config),
            frame=encoding["frame"],
            action_scale=float(encoding["action_scale"]),
            eval_seed=int(config["eval_seed"]),
            eval_episodes=int(config["eval_episodes"]),
            eval_steps=config.get("eval_steps"),
            eval_overrides=world_overrides(config, "eval_overrides"),
        )

    def world_config(self) -> WorldConfig:
        """The world trained on."""
        return make_config(self.scenario, **self.world_overrides)

    def layout(self) -> dict[str, slice]:
        """The observation layout of the world trained on."""
        from swarm_env.world import World

        return dict(World(self.world_config(), num_envs=1).layout)

    def held_out_world(self, scenario: str | None = None, overrides: Mapping[str, Any] | None = None) -> WorldConfig:
        """The evaluation world: the training overrides, the scenario's own ``max_cycles`` (with
        ``overrides``), then ``overrides`` and the evaluation overrides. ``scenario`` defaults to the
        run's (a mixture run evaluates on other worlds too, :func:`agents.world_mix.evaluate_mixture`)."""
        scenario = self.scenario if scenario is None else scenario
        overrides = dict(overrides or {})
        fields = {
            **self.world_overrides,
            "max_cycles": make_config(scenario, **overrides).max_cycles,
            **overrides,
            **self.eval_overrides,
        }
        return make_config(scenario, **fields)


# ---------------------------------------------------------------------------- held-out evaluation
class RewardProbe:
    """Wraps a policy and accumulates the world's rewards through the rollout's step hook."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy
        self.total = 0.0
        self.count = 0

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return self.policy.act_batch(obs)

    def record(self, result: Any, was_alive: np.ndarray) -> None:
        self.total += float(result.rewards[was_alive].sum())
        self.count += int(was_alive.sum())

    def mean_reward(self) -> float:
        return self.total / max(self.count, 1)


def evaluate_held_out(policy: Any, config: Mapping[str, Any], steps: int | None = None) -> dict[str, float]:
    """The held-out evaluation of every backend: ``policy`` (``act_batch``) on ``eval_episodes``
    episodes of :meth:`RunConfig.held_out_world` reset with ``eval_seed``, for ``steps`` (default
    the config's ``eval_steps``, else the full episode); the metrics of
    :func:`agents.metrics.summarise` and ``reward``, the mean reward per living agent-step (the
    selection score, :data:`SELECTION_SCORE`)."""
    run = RunConfig.of(config)
    return evaluate_on(policy, run.held_out_world(), run, steps)


def evaluate_on(policy: Any, world_config: WorldConfig, run: RunConfig, steps: int | None = None) -> dict[str, float]:
    """``policy`` on ``run.eval_episodes`` episodes of ``world_config`` reset with
    ``run.eval_seed``, for ``steps`` (default ``run.eval_steps``, else the full episode): the
    metrics of :func:`agents.metrics.summarise` and the mean reward per living agent-step."""
    probe = RewardProbe(policy)
    steps = run.eval_steps if steps is None else steps
    r = rollout(world_config, probe, run.eval_episodes, run.eval_seed, steps, on_step=probe.record)
    return {**summarise(r), SELECTION_SCORE: probe.mean_reward()}


def selection_key(config: Mapping[str, Any]) -> str:
    """The figure a run's best checkpoint is chosen by: :data:`SELECTION_SCORE`, or for a run over
    a mixture of worlds ``log_error_score`` (:func:`agents.world_mix.evaluate_mixture`: rewards of
    different worlds do not add up to a measure of tracking)."""
    return "log_error_score" if config.get("train_mix") else SELECTION_SCORE


def is_better(figures: Mapping[str, float], best_score: float, key: str = SELECTION_SCORE) -> bool:
    """The best-checkpoint rule: a held-out evaluation beats the best so far when its ``key``
    (:func:`selection_key`) is strictly higher."""
    return float(figures[key]) > best_score


def append_row(path: Path, row: Mapping[str, Any]) -> None:
    """Append ``row`` to the CSV file ``path`` (``evaluations.csv``, ``progress.csv``), with a
    header when the file is new."""
    new = not path.is_file()
    with open(path, "a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)
