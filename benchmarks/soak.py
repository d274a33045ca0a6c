"""Soak test: many batched steps over every scenario with every fault on.

Checks that observations and rewards stay finite and that memory does not grow. CI runs a short
version (``tests/test_soak.py``); ``python -m benchmarks.soak --steps 100000`` runs the long one.
"""

from __future__ import annotations

import argparse
import tracemalloc

import numpy as np

from swarm_env import World, list_scenarios, make_config
from swarm_env.argtypes import positive_int

FAULTS = {"noise_c": 0.01, "noise_grad": 0.05, "failure_rate": 0.02, "message_loss": 0.3, "actuation_lag": 0.05}


def soak(total_steps: int, num_envs: int = 16, seed: int = 0) -> dict:
    """Step every scenario for its share of ``total_steps`` batched steps; returns figures.

    Random velocities of a few units drive the agents; an env whose agents have all left or
    failed, or that reached ``max_cycles``, is reset (as the vector env does).
    """
    rng = np.random.default_rng(seed)
    scenarios = list_scenarios()
    per = max(1, total_steps // len(scenarios))
    worlds = {name: World(make_config(name, **FAULTS), num_envs) for name in scenarios}
    for w in worlds.values():
        w.reset(seed=seed)
    tracemalloc.start()
    peaks, bad = [], 0
    for block in range(4):
        for _name, w in worlds.items():
            for _ in range(per // 4):
                r = w.step(rng.normal(0.0, 2.0, (w.num_envs, w.n_agents, w.dim)))
                obs = w.observe()
                bad += int(not np.isfinite(obs).all()) + int(not np.isfinite(r.rewards).all())
                done = r.truncated | ~w.alive.any(axis=1)
                if done.any():
                    w.reset(envs=done)
        peaks.append(tracemalloc.get_traced_memory()[0])
        if block == 0:
            tracemalloc.reset_peak()
    tracemalloc.stop()
    return {"steps": per * len(scenarios), "non_finite": bad, "memory_bytes_after_blocks": peaks}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=positive_int, default=100_000)
    parser.add_argument("--num-envs", type=positive_int, default=16)
    args = parser.parse_args(argv)
    result = soak(args.steps, args.num_envs)
    print(result)
    growth = result["memory_bytes_after_blocks"][-1] - result["memory_bytes_after_blocks"][1]
    print(f"non-finite values: {result['non_finite']}; memory growth after warm-up: {growth} bytes")
    return 0 if result["non_finite"] == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
