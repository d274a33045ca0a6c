"""The tuned snake under every fault scenario: tracking error, and how fast the ring respreads
after losing agents.

``python -m benchmarks.faults`` prints a Markdown table. The respread time is the time from the
failures until the largest angular gap between neighbouring agents on the circle is back within
1.5 times the even spacing of the survivors.
"""

from __future__ import annotations

import argparse

import numpy as np

from baselines import make_policy
from swarm_env import World, make_config
from swarm_env.argtypes import non_negative_int, positive_int
from swarm_env.episodes import run_episodes

FAULT_SCENARIOS = ("paper_2d_swarm", "paper_2d_swarm_noisy", "paper_2d_swarm_lossy", "paper_2d_swarm_lag", "paper_2d_swarm_failures")


def gap_ratio(positions: np.ndarray, alive: np.ndarray) -> float:
    """Largest angular gap between living agents (about the origin) over the even spacing, from
    one env's positions ``(N, 2)`` and alive flags ``(N,)``."""
    live = positions[alive]
    angle = np.sort(np.arctan2(live[:, 1], live[:, 0]))
    gaps = np.diff(np.concatenate([angle, angle[:1] + 2 * np.pi]))
    return float(gaps.max() * live.shape[0] / (2 * np.pi))


def run(scenario: str, steps: int = 1000, seed: int = 0, policy: str = "snake", **overrides) -> dict:
    """Run ``policy`` on ``scenario`` (:func:`swarm_env.episodes.run_episodes`); error figures
    after t = 1 and the respread time."""
    world = World(make_config(scenario, **overrides), num_envs=1)
    record = run_episodes(world, make_policy(policy, world), seed=seed, steps=steps)
    errors_a = record.metrics["mean_relative_error"][1:, 0]
    gaps_a = np.array([gap_ratio(p, a) for p, a in zip(record.positions[1:, 0], record.alive[1:, 0])])
    t = world.config.dt * np.arange(1, record.steps + 1)
    agents = np.where(record.alive[1:, 0], record.relative_error[1:, 0], 0.0)[t >= 1]  # (T, N), dead agents 0
    out = {
        "scenario": scenario,
        "mean_error": float(errors_a[t >= 1].mean()),
        "max_mean_error": float(errors_a[t >= 1].max()),  # the largest swarm mean over time
        "worst_error": float(agents.max()),  # the worst agent at the worst time
        "agents_over_5pct": int((agents.max(axis=0) > 0.05).sum()),
        "alive": int(world.alive.sum()),
        "min_pair_distance": float(record.metrics["min_pair_distance"][1:, 0].min()),  # over the whole run
        "last_pair_distance": float(record.metrics["min_pair_distance"][-1, 0]),
    }
    schedule = world.config.failure_schedule
    if schedule:
        t_fail = max(time for time, _ in schedule)
        after = t > t_fail
        ok = np.flatnonzero(after & (gaps_a <= 1.5))
        out["gap_after_failure"] = float(gaps_a[after][0])
        out["respread_time"] = float(t[ok[0]] - t_fail) if ok.size else float("nan")
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m benchmarks.faults [--steps N] [--seed S]``: runs the tuned snake on every fault
    scenario and prints the Markdown table of the module docstring; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=positive_int, default=1000)
    parser.add_argument("--seed", type=non_negative_int, default=0)
    args = parser.parse_args(argv)
    print(
        "| scenario | swarm mean error (t >= 1) | largest swarm mean (t >= 1) | worst agent (t >= 1) | agents ever > 5% "
        "(t >= 1) | agents left | closest pair (whole run) | closest pair (last step) | respread after failures |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name in FAULT_SCENARIOS:
        r = run(name, args.steps, args.seed)
        respread = f"{r['respread_time']:.2f} time units (gap {r['gap_after_failure']:.1f}x at failure)" if "respread_time" in r else ""
        print(
            f"| {name} | {100 * r['mean_error']:.3f}% | {100 * r['max_mean_error']:.3f}% | {100 * r['worst_error']:.3f}% "
            f"| {r['agents_over_5pct']} | {r['alive']} | {r['min_pair_distance']:.3f} | {r['last_pair_distance']:.3f} | {respread} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
