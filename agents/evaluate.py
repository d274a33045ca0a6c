"""Run policies on the same seeds and compare them: ``swarm-env eval``.

``evaluate("paper_2d_swarm", ["snake", "random", "ppo:runs/ppo"], episodes=8, seed=0, out="cmp")``
runs each policy on ``episodes`` copies of the scenario, stepped together in one batched
:class:`~swarm_env.world.World` reset with ``seed`` (so every policy sees the same starts, and on
``random_field_2d`` the same fields), for ``max_cycles`` steps, and writes into ``out``:

| file | content |
| --- | --- |
| ``results.md``, ``results.csv`` | one row per policy, the columns below |
| ``error_vs_time.png`` | the swarm's mean relative error against time, mean over episodes, per policy |
| ``snapshot_<policy>.png`` | the first episode at its end, top-down, with the agents' trails |

| column | meaning |
| --- | --- |
| ``mean_error`` | relative error of the living agents, averaged over agents, time and episodes |
| ``tracking_error`` | the same over the second half of the episode (after the approach) |
| ``final_error`` | at the last step, mean over episodes |
| ``time_to_reach`` | first time every living agent is within 5% of the boundary, mean over the episodes that got there (``reached`` says how many) |
| ``speed_along`` | velocity along the boundary tangent (the paper's direction of travel positive) of the agents within 5% of it, mean over agents, time and episodes |
| ``coverage`` | at the last step (see :meth:`World.metrics`), mean over episodes |
| ``collisions`` | agent-steps closer than ``min_distance`` to another agent, per episode |
| ``min_pair_distance`` | smallest distance between two agents over every step of every episode |
| ``alive`` | fraction of agents still in the domain at the end |

Relative error is the env's (see :mod:`swarm_env.targets`).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from swarm_env.config import WorldConfig, is_int
from swarm_env.episodes import run_episodes
from swarm_env.scenarios import make_config
from swarm_env.world import StepResult, World

REACH_TOLERANCE = 0.05
COLUMNS = (
    "policy",
    "mean_error",
    "tracking_error",
    "final_error",
    "time_to_reach",
    "reached",
    "speed_along",
    "coverage",
    "collisions",
    "min_pair_distance",
    "alive",
)


@dataclass
class Rollout:
    """Per-step figures of ``E`` episodes: arrays ``(T + 1, E)`` (index 0 is the start), except
    ``speed_along`` ``(T, E)``; ``trail`` ``(T + 1, N, dim)`` are the positions of episode 0."""

    t: np.ndarray
    mean_error: np.ndarray
    max_error: np.ndarray
    coverage: np.ndarray
    collisions: np.ndarray
    min_pair_distance: np.ndarray
    alive: np.ndarray
    speed_along: np.ndarray
    trail: np.ndarray
    world: World


def rollout(
    config: WorldConfig,
    policy: Any,
    episodes: int,
    seed: int,
    steps: int | None = None,
    on_step: Callable[[StepResult, np.ndarray], None] | None = None,
    world: World | None = None,
) -> Rollout:
    """Run ``policy`` (``act_batch(obs) -> velocities``) on ``episodes`` envs reset with ``seed``
    for ``steps`` steps (default ``max_cycles``) through :func:`swarm_env.episodes.run_episodes`;
    no env is reset on the way. ``on_step(result, was_alive)`` sees each step's
    :class:`~swarm_env.world.StepResult`. ``world`` (``episodes`` envs of ``config``) is used
    instead of a new one when given."""
    if world is None:
        world = World(config, num_envs=episodes)
    elif world.num_envs != episodes:
        raise ValueError(f"world has {world.num_envs} envs, episodes is {episodes}")
    run = run_episodes(world, policy, seed=seed, steps=steps, on_step=on_step)
    # speed along the tangent sensed before each step, of the agents near the boundary then and alive after
    v_along = np.sum(np.diff(run.positions, axis=0) * run.tangent[:-1], axis=-1) / config.dt
    counted = run.alive[:-1] & (run.relative_error[:-1] < REACH_TOLERANCE) & run.alive[1:]
    with np.errstate(invalid="ignore"):
        speed_along = np.where(counted, v_along, 0.0).sum(axis=2) / np.where(
            counted.any(axis=2), counted.sum(axis=2), np.nan
        )
    m = run.metrics
    return Rollout(
        t=run.t[:, 0],
        mean_error=m["mean_relative_error"],
        max_error=m["max_relative_error"],
        coverage=m["coverage"],
        collisions=m["collisions"],
        min_pair_distance=m["min_pair_distance"],
        alive=m["alive"] / config.n_agents,
        speed_along=speed_along,
        trail=run.positions[:, 0],
        world=world,
    )


def _nanmean(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=float)
    finite = np.isfinite(x)
    return float(x[finite].mean()) if finite.any() else float("nan")


def summarise(r: Rollout) -> dict[str, float]:
    """The table's figures (see the module docstring) for one rollout."""
    steps = r.mean_error.shape[0] - 1
    reached_at = np.full(r.mean_error.shape[1], np.nan)
    inside = r.max_error < REACH_TOLERANCE
    for e in range(inside.shape[1]):  # over episodes, outside any hot path
        hits = np.flatnonzero(inside[:, e])
        if hits.size:
            reached_at[e] = r.t[hits[0]]
    half = max(1, steps // 2)
    finite_pairs = r.min_pair_distance[np.isfinite(r.min_pair_distance)]
    return {
        "mean_error": _nanmean(r.mean_error[1:]),
        "tracking_error": _nanmean(r.mean_error[half:]),
        "final_error": _nanmean(r.mean_error[-1]),
        "time_to_reach": _nanmean(reached_at),
        "reached": int(np.isfinite(reached_at).sum()),
        "speed_along": _nanmean(r.speed_along),
        "coverage": _nanmean(r.coverage[-1]),
        "collisions": float(r.collisions[1:].sum(axis=0).mean()),
        "min_pair_distance": float(finite_pairs.min()) if finite_pairs.size else float("nan"),
        "alive": float(r.alive[-1].mean()),
    }


# ---------------------------------------------------------------------------- tables and plots
def _fmt(key: str, value: Any, episodes: int) -> str:
    if key == "policy":
        return str(value)
    if key == "reached":
        return f"{value}/{episodes}"
    if isinstance(value, float) and not np.isfinite(value):
        return "never" if key == "time_to_reach" else "n/a"
    if key in ("mean_error", "tracking_error", "final_error"):
        return f"{100 * value:.2f}%"
    if key in ("coverage", "alive"):
        return f"{100 * value:.0f}%"
    if key == "collisions":
        return f"{value:.1f}"
    return f"{value:.3f}"


def write_tables(rows: list[dict[str, Any]], out: Path, header: str, episodes: int) -> None:
    """``results.csv`` (raw numbers) and ``results.md`` (formatted) from the summary rows."""
    with open(out / "results.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(COLUMNS))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row[k] for k in COLUMNS})
    lines = [header, "", "| " + " | ".join(COLUMNS) + " |", "|" + " --- |" * len(COLUMNS)]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(k, row[k], episodes) for k in COLUMNS) + " |")
    (out / "results.md").write_text("\n".join(lines) + "\n")


def _safe_name(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", spec).strip("_") or "policy"


def plot_errors(results: dict[str, Rollout], path: Path, title: str) -> None:
    """Mean relative error against time, one line per policy (log scale)."""
    from swarm_env.render import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.5, 4.0), dpi=100)
    for name, r in results.items():
        finite = np.isfinite(r.mean_error)
        total = np.where(finite, r.mean_error, 0.0).sum(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = total / finite.sum(axis=1)  # NaN once every agent has left
        ax.plot(r.t[: len(mean)], np.maximum(mean, 1e-5), label=name, lw=1.2)
    ax.set_yscale("log")
    ax.set_xlabel("t")
    ax.set_ylabel("mean relative error")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_snapshot(r: Rollout, name: str, path: Path) -> None:
    """Episode 0 at its end with each agent's trail."""
    from swarm_env.render import Renderer, _pyplot

    plt = _pyplot()
    renderer = Renderer(r.world, env_index=0)
    trails = [r.trail[:, i] for i in range(r.trail.shape[1])]
    ax = renderer.draw(trails=trails, title=f"{name}  t = {r.t[-1]:.2f}")
    ax.figure.savefig(path)
    plt.close(ax.figure)


# ---------------------------------------------------------------------------- the harness
def evaluate(
    scenario: str,
    policies: Sequence[str],
    episodes: int = 8,
    seed: int = 0,
    out: str | Path | None = None,
    steps: int | None = None,
    plots: bool = True,
    **overrides: Any,
) -> list[dict[str, Any]]:
    """Run every policy of ``policies`` (specs of :func:`agents.policies.make_any_policy`) on the
    same ``episodes`` seeded starts; return the summary rows and, with ``out``, write the tables
    and plots there (see the module docstring). ``overrides`` are WorldConfig fields."""
    from agents.policies import make_any_policy

    if not policies:
        raise ValueError("policies must name at least one policy")
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    if steps is not None and not (is_int(steps) and steps >= 1):
        raise ValueError(f"steps must be a positive int or None (the scenario's max_cycles), got {steps!r}")
    config = make_config(scenario, **overrides)
    rows, results = [], {}
    for spec in policies:
        probe = World(config, num_envs=episodes)
        policy = make_any_policy(spec, probe, seed=seed)
        r = rollout(config, policy, episodes, seed, steps)
        results[spec] = r
        rows.append({"policy": spec, **summarise(r)})
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        changed = {k: v for k, v in overrides.items()}
        length = config.max_cycles if steps is None else steps
        header = f"# {config.name}: {episodes} episodes of {length} steps, seed {seed}" + (
            f", overrides {json.dumps(changed, default=str)}" if changed else ""
        )
        write_tables(rows, out, header, episodes)
        if plots:
            plot_errors(results, out / "error_vs_time.png", header.lstrip("# "))
            for spec, r in results.items():
                plot_snapshot(r, spec, out / f"snapshot_{_safe_name(spec)}.png")
    return rows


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


def policy_spec_problem(spec: str) -> str | None:
    """Why ``spec`` (see :func:`agents.policies.make_any_policy`) cannot name a policy, or None;
    checks names and that a run directory holds a ``config.json``, without loading anything."""
    from agents.policies import LEARNED_PREFIXES

    prefix, sep, rest = spec.partition(":")
    if sep and prefix in (*LEARNED_PREFIXES, "rllib", "benchmarl"):
        if not rest:
            return f"{spec!r} needs a run directory after the colon, e.g. {prefix}:runs/{prefix}"
        if not (Path(rest) / "config.json").is_file():
            return f"{spec!r}: no config.json in {rest!r} (is it a training output directory?)"
        return None
    from baselines import POLICY_NAMES

    if spec not in POLICY_NAMES:
        learned = ", ".join(f"{p}:DIR" for p in (*LEARNED_PREFIXES, "rllib", "benchmarl"))
        return f"unknown policy {spec!r}; expected one of: {', '.join(POLICY_NAMES)}, {learned}"
    return None


def build_parser() -> argparse.ArgumentParser:
    from swarm_env.cli import non_negative_int, positive_int
    from swarm_env.scenarios import list_scenarios

    p = argparse.ArgumentParser(prog="swarm-env eval", description="Compare policies on the same seeds.")
    p.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    p.add_argument(
        "--policies",
        default="snake,random",
        help="comma-separated: snake, snake-faithful, gradient-tangent, random, ppo:DIR, rllib:DIR, benchmarl:DIR (with their extras), ...",
    )
    p.add_argument("--episodes", type=positive_int, default=8)
    p.add_argument("--seed", type=non_negative_int, default=0)
    p.add_argument(
        "--steps", type=positive_int, default=None, help="steps per episode (default: the scenario's max_cycles)"
    )
    p.add_argument("--out", default="eval_out")
    p.add_argument("--no-plots", action="store_true")
    p.add_argument("--threads", type=positive_int, default=1, help="torch and numba threads")
    add_key_value_option(p, "--override", "-o", help="a WorldConfig field, e.g. start_jitter=0.05")
    return p


def main(argv: list[str] | None = None) -> int:
    """``swarm-env eval``: print the Markdown table and write the files into ``--out``."""
    from agents.train import set_threads

    parser = build_parser()
    args = parser.parse_args(argv)
    policies = [p.strip() for p in args.policies.split(",") if p.strip()]
    if not policies:
        parser.error(f"argument --policies: expected at least one policy name, got {args.policies!r}")
    for spec in policies:
        problem = policy_spec_problem(spec)
        if problem:
            parser.error(f"argument --policies: {problem}")
    overrides = parsed_overrides(parser, "--override", args.override)
    try:
        make_config(args.scenario, **overrides)
    except (ValueError, TypeError) as exc:
        parser.error(f"argument --override: {exc}")
    if Path(args.out).exists() and not Path(args.out).is_dir():
        parser.error(f"argument --out: {args.out!r} exists and is not a directory")
    set_threads(args.threads)
    evaluate(
        args.scenario,
        policies,
        episodes=args.episodes,
        seed=args.seed,
        out=args.out,
        steps=args.steps,
        plots=not args.no_plots,
        **overrides,
    )
    print((Path(args.out) / "results.md").read_text())
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
