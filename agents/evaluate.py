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
| ``collisions_after_5`` | the same from step 5 on (pairs that start too close are the start's fault, not the policy's) |
| ``min_pair_distance`` | smallest distance between two agents over every step of every episode |
| ``alive`` | fraction of agents still in the domain at the end |

Relative error is the env's (see :mod:`swarm_env.targets`).
"""

from __future__ import annotations

import argparse
import csv
import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.backends import make_any_policy, policy_spec_problem
from agents.metrics import COLUMNS, Rollout, rollout, summarise
from agents.runs import add_key_value_option, parsed_overrides, set_threads
from swarm_env.config import is_int
from swarm_env.scenarios import make_config
from swarm_env.world import World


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
    if key in ("collisions", "collisions_after_5"):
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
    """Run every policy of ``policies`` (specs of :func:`agents.backends.make_any_policy`) on the
    same ``episodes`` seeded starts; return the summary rows and, with ``out``, write the tables
    and plots there (see the module docstring). ``overrides`` are WorldConfig fields."""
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``swarm-env eval``: the scenario, the comma-separated policy specs,
    episodes, seed, steps and world overrides."""
    from swarm_env.argtypes import non_negative_int, positive_int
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
