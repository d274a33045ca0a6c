"""Where the time of a step goes: each stage of the compiled step timed on its own.

``python -m benchmarks.profile_step [--envs 1024] [--scenario paper_2d_swarm]`` prints a table of
nanoseconds per agent-step for each stage of :func:`swarm_env.kernels.step._world_step` (its ``"circle"`` schedule), each run
single-threaded on the same state (the per-env functions the fused step calls, looped over the
envs), then the whole fused step single-threaded and parallel, the vector-env adapter on top of
it, and the sensing floor of ``swarm-env bench``. Every figure is the fastest of ``--repeats``
timings (the machine is shared: the minimum is the least disturbed).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from numba import njit

from swarm_env import World, make_config
from swarm_env.argtypes import positive_int
from swarm_env.kernels import PARAM, build, dynamics, neighbours, observation, rewards, sensing, step_params
from swarm_env.vector import BoundaryVecEnv


@njit(nogil=True)
def _sense_only(points, centre, radius, centres, sigma, weights, offset, c, g, level, level_grad, nearest, distance, tangent):
    for e in range(points.shape[0]):
        sensing._sense_env(points, e, True, True, centre, radius, centres, sigma, weights, offset,
                           c, g, level, level_grad, nearest, distance, tangent)


def _best(fn: Callable[[], object], repeats: int, min_time: float = 0.05) -> float:
    """Fastest seconds per call of ``fn``."""
    fn()
    calls = 1
    start = time.perf_counter()
    while time.perf_counter() - start < min_time:
        fn()
        calls += 1
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def profile(scenario: str = "paper_2d_swarm", num_envs: int = 1024, repeats: int = 7, warm_steps: int = 50) -> list[tuple[str, float]]:
    """``(stage, ns per agent-step)`` rows."""
    cfg = make_config(scenario, max_cycles=10**9)
    world = World(cfg, num_envs)
    world.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(warm_steps):  # a state that has moved off the start
        world.step(rng.normal(0.0, 1.0, world.positions.shape))
        world.observe()
    e, n, dim = world.positions.shape
    agents = e * n
    s, f, tgt = world.sensing, world.field, world.target
    t = world.t
    centre, radius = tgt.centre_at(f, t), tgt.radius_at(t)
    pos = world.positions.copy()
    k = max(cfg.proximity_k, 1)
    c, level, dist, rel = (np.empty((e, n)) for _ in range(4))
    g, lg, near, tan = (np.empty((e, n, dim)) for _ in range(4))
    idx, pd, pm = np.empty((e, n, k), np.int64), np.empty((e, n, k)), np.empty((e, n, k), bool)
    params = step_params(cfg, f.offset)
    params[PARAM.domain_radius] = 1e9  # nobody leaves while the Euler step is timed
    disp, clipped, outside = np.empty((e, n, dim)), np.empty((e, n), bool), np.empty((e, n), bool)
    obs = np.empty((e, n, world.obs_size), np.float32)
    terms = [np.empty((e, n)) for _ in range(4)]
    zero = np.zeros_like(pos)
    lidx, lmask = np.ascontiguousarray(s.link_idx), np.ascontiguousarray(s.link_mask)
    pidx, pmask = np.ascontiguousarray(s.prox_idx), np.ascontiguousarray(s.prox_mask)
    live = world.alive
    stages: list[tuple[str, Callable[[], object]]] = [
        ("field and target (2 field evaluations per agent)", lambda: _sense_only(
            pos, centre, radius, f.centres, f.sigma, f.weights, f.offset, c, g, level, lg, near, dist, tan)),
        ("k-nearest search", lambda: neighbours._neighbours_serial(pos, live, cfg.sensing_radius, idx, pd, pm)),
        ("observation fill", lambda: observation._fill_observation_serial(
            obs, pos, live, s.c, s.grad_c, s.sample.level, s.sample.level_grad, lidx, lmask, pidx, pmask,
            pos, pos, world._offsets)),
        ("Euler step", lambda: dynamics._euler_step_serial(pos.copy(), zero, live, params, disp, clipped, outside)),
        ("rewards", lambda: rewards._reward_terms_serial(
            disp, tan, s.relative_error, s.prox_dist, live, params, *terms)),
    ]
    rows = [(name, 1e9 * _best(fn, repeats) / agents) for name, fn in stages]
    rows.append(("sum of the stages", sum(r[1] for r in rows)))

    def fused(threshold: int) -> float:
        saved = build.PARALLEL_THRESHOLD
        build.PARALLEL_THRESHOLD = threshold
        try:
            w = World(make_config(scenario, max_cycles=10**9, domain_radius=1e9), num_envs)
            w.reset(seed=0)
            return 1e9 * _best(lambda: (w.step(zero), w.observe()), repeats) / agents
        finally:
            build.PARALLEL_THRESHOLD = saved

    rows.append(("fused step + observe, 1 thread", fused(10**12)))
    rows.append(("fused step + observe, parallel", fused(0 if num_envs > 1 else 10**12)))
    venv = BoundaryVecEnv(scenario, num_envs, max_cycles=10**9, domain_radius=1e9)
    venv.reset()
    actions = np.zeros((venv.num_envs, dim), np.float32)
    rows.append(("vector env step (SB3 adapter included)", 1e9 * _best(lambda: venv.step(actions), repeats) / agents))
    from swarm_env.fields import concentration

    def floor() -> None:
        concentration(world.positions, f.centres, f.sigma, f.weights, f.offset)
        concentration(s.sample.nearest, f.centres, f.sigma, f.weights, f.offset)

    rows.append(("sensing floor (swarm-env bench, parallel)", 1e9 * _best(floor, repeats) / agents))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.profile_step", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper_2d_swarm")
    parser.add_argument("--envs", type=positive_int, default=1024)
    parser.add_argument("--repeats", type=positive_int, default=7)
    args = parser.parse_args(argv)
    rows = profile(args.scenario, args.envs, args.repeats)
    print(f"{args.scenario}, E = {args.envs}: ns per agent-step (fastest of {args.repeats})\n")
    print("| stage | ns / agent-step |\n| --- | --- |")
    for name, ns in rows:
        print(f"| {name} | {ns:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
