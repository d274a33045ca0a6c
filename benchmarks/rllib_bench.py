"""RLlib sampling throughput and a short learning curve against SB3 (needs the ``rllib`` extra).

``python -m benchmarks.rllib_bench throughput --runners 0 1 2`` times RLlib's sampling alone
(no learning): each measured round every ``EnvRunner`` samples ``--steps`` agent-steps (``--steps / 25`` env-steps) of
``paper_2d_swarm`` (25 agents) with the untrained PPO module, in parallel; the figure is agent-steps
per second over all runners, after one warm-up round. ``0`` runners samples in the driver. The
plain ParallelEnv stepped with random velocities (uniform in ``[-1, 1]``) in the driver is timed
beside it as the ceiling of one process.

``python -m benchmarks.rllib_bench curve --steps 200000 --out bench_out/rllib_curve`` trains RLlib
PPO (:func:`agents.rllib_train.train_rllib`) and SB3 PPO (:func:`agents.train.train`) for the
same budget of agent-steps with the same task (the SB3 path's frame, action scale and world), the
same world overrides and the same held-out evaluation every ``--eval-every`` agent-steps, and
writes ``curve.csv``, ``curve.md`` and ``curve.png`` (held-out reward and mean relative error
against agent-steps and against wall-clock seconds).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time
from pathlib import Path
from typing import Any

from swarm_env.argtypes import non_negative_int, positive_int

SCENARIO = "paper_2d_swarm"


def env_alone(steps: int, **overrides: Any) -> float:
    """Agent-steps per second of the ParallelEnv stepped with random velocities in this process."""
    import numpy as np

    import swarm_env

    env = swarm_env.parallel_env(SCENARIO, **overrides)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    velocities = rng.uniform(-1.0, 1.0, (steps, env.config.n_agents, env.config.dim)).astype(np.float32)

    def run() -> int:
        env.reset(seed=0)
        count = 0
        for v in velocities:
            if not env.agents:
                env.reset()
            count += len(env.agents)
            env.step({a: v[i] for i, a in enumerate(env.agents)})
        return count

    run()  # warm-up: numba compiles kernels as code paths are first met
    start = time.perf_counter()
    count = run()
    return count / (time.perf_counter() - start)


def sampling_throughput(runners: int, steps: int, rounds: int, **overrides: Any) -> dict[str, Any]:
    """Agent-steps per second of RLlib sampling with ``runners`` env runners (see the module docstring)."""
    from agents.rllib_train import build_config, ppo_config

    config = build_config(SCENARIO, None, 1, runners, 0, world_overrides=overrides)
    algo = ppo_config(config).build_algo()
    group = algo.env_runner_group
    remote = runners > 0
    env_steps = max(1, steps // config["world_config"]["n_agents"])  # the runners count env-steps

    def one_round() -> int:
        counts = group.foreach_env_runner(
            lambda er: sum(e.agent_steps() for e in er.sample(num_timesteps=env_steps, explore=True)),
            local_env_runner=not remote,
        )
        return int(sum(counts))

    try:
        one_round()  # warm-up: actor start, first reset, torch kernels
        start, total = time.perf_counter(), 0
        for _ in range(rounds):
            total += one_round()
        seconds = time.perf_counter() - start
    finally:
        algo.stop()
    return {
        "env_runners": runners,
        "agent_steps": total,
        "seconds": round(seconds, 2),
        "agent_steps_per_s": round(total / seconds),
    }


def throughput(runners: list[int], steps: int, rounds: int, num_cpus: int) -> list[dict[str, Any]]:
    """The throughput table: the env alone, then RLlib sampling for each runner count."""
    import ray

    rows = [{"env_runners": "env alone", "agent_steps_per_s": round(env_alone(max(100, steps // 25)))}]
    ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    try:
        for k in runners:
            rows.append(sampling_throughput(k, steps, rounds))
            print(json.dumps(rows[-1]), flush=True)
    finally:
        ray.shutdown()
    return rows


# ---------------------------------------------------------------------------- the learning curve
def _read(path: Path) -> list[dict[str, float]]:
    with open(path) as fh:
        return [
            {k: float(v) if v not in ("", "nan") else float("nan") for k, v in row.items()}
            for row in csv.DictReader(fh)
        ]


def curve(steps: int, eval_every: int, eval_episodes: int, out: Path, runners: int, seed: int) -> list[dict[str, Any]]:
    """Train both backends for ``steps`` agent-steps; return the merged evaluation rows."""
    from agents.rllib_train import train_rllib
    from agents.train import train

    out.mkdir(parents=True, exist_ok=True)
    timing: dict[str, float] = {}
    began: dict[str, float] = {"sb3": time.time()}
    start = time.perf_counter()
    train(
        SCENARIO,
        algo="ppo",
        total_steps=steps,
        num_envs=8,
        seed=seed,
        out=out / "sb3",
        eval_every=eval_every,
        eval_episodes=eval_episodes,
        checkpoint_every=10 * steps,
        progress_bar=False,
    )
    timing["sb3"] = time.perf_counter() - start
    began["rllib"] = time.time()
    start = time.perf_counter()
    train_rllib(
        SCENARIO,
        total_steps=steps,
        num_env_runners=runners,
        seed=seed,
        out=out / "rllib",
        eval_every=eval_every,
        eval_episodes=eval_episodes,
        num_cpus=max(1, runners),
        verbose=False,
    )
    timing["rllib"] = time.perf_counter() - start
    rows = []
    for backend in ("sb3", "rllib"):
        evals = _read(out / backend / "evaluations.csv")
        for e in evals:
            rows.append(
                {
                    "backend": backend,
                    "agent_steps": int(e["steps"]),
                    "wall_seconds": round(e["wall_time"] - began[backend], 1),
                    "reward": round(e["reward"], 4),
                    "mean_error": round(e["mean_error"], 4),
                    "speed_along": round(e["speed_along"], 3),
                }
            )
    with open(out / "curve.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = [
        f"# {SCENARIO}: PPO, {steps} agent-steps, held-out evaluation every {eval_every} ({eval_episodes} episodes)",
        "",
        f"total seconds: SB3 {timing['sb3']:.0f}, RLlib ({runners} env runner(s)) {timing['rllib']:.0f}",
        "",
        "| " + " | ".join(rows[0]) + " |",
        "|" + " --- |" * len(rows[0]),
    ]
    lines += ["| " + " | ".join(str(v) for v in r.values()) + " |" for r in rows]
    (out / "curve.md").write_text("\n".join(lines) + "\n")
    _plot(rows, out / "curve.png", lines[0].lstrip("# "))
    return rows


def _plot(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    from swarm_env.render import _pyplot

    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), dpi=100)
    for backend in ("sb3", "rllib"):
        mine = [r for r in rows if r["backend"] == backend]
        x = [r["agent_steps"] for r in mine]
        axes[0].plot(x, [r["reward"] for r in mine], marker="o", label=backend)
        axes[1].plot(x, [r["mean_error"] for r in mine], marker="o", label=backend)
    axes[0].set_ylabel("held-out reward per agent-step")
    axes[1].set_ylabel("held-out mean relative error")
    axes[1].set_yscale("log")
    for ax in axes:
        ax.set_xlabel("agent-steps")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.rllib_bench", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="what", required=True)
    t = sub.add_parser("throughput", help="RLlib sampling agent-steps/s with K env runners")
    t.add_argument("--runners", type=non_negative_int, nargs="+", default=[1, 2])
    t.add_argument("--steps", type=positive_int, default=10_000, help="agent-steps per runner per round")
    t.add_argument("--rounds", type=positive_int, default=3)
    t.add_argument("--num-cpus", type=positive_int, default=os.cpu_count() or 2)
    c = sub.add_parser("curve", help="learning curve: RLlib PPO vs SB3 PPO, same budget")
    c.add_argument("--steps", type=positive_int, default=200_000, help="agent-steps per backend")
    c.add_argument("--eval-every", type=positive_int, default=50_000)
    c.add_argument("--eval-episodes", type=positive_int, default=2)
    c.add_argument("--runners", type=non_negative_int, default=0, help="RLlib env runners (0: sample in the driver)")
    c.add_argument("--seed", type=non_negative_int, default=0)
    c.add_argument("--out", default="bench_out/rllib_curve")
    args = p.parse_args(argv)
    if args.what == "throughput":
        rows = throughput(args.runners, args.steps, args.rounds, args.num_cpus)
    else:
        rows = curve(args.steps, args.eval_every, args.eval_episodes, Path(args.out), args.runners, args.seed)
    print(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
