"""Two checkouts of swarm_env timed side by side: ``World.step`` (+ ``observe``) and the SB3 vector env.

``python -m benchmarks.paired_step --base /path/to/old --new /path/to/new [--rounds 5] [--threads 1] [--rows A,B]``
runs each checkout in its own subprocess (``PYTHONPATH=<checkout>``, its own numba cache dir),
alternating the order every round, and prints a table of microseconds per step: per round the
fastest of 7 timings after a warm-up, then the median over rounds and the fastest round. With
``--threads 1`` numba runs one thread and the clock is the thread's CPU time, which a shared
machine disturbs least; without it, numba's default threads and wall time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

#: ``(label, scenario, envs, how)``: ``how`` is "fused", "staged" (``world.fused = False``), "lost"
#: (fused, every agent moved 1.5 along x after the reset: off the gyre's blob, where the field is
#: flat and the level set's Newton steps cannot reach it) or "vector".
ROWS = [
    ("paper_2d_swarm", "paper_2d_swarm", 1, "fused"),
    ("paper_2d_swarm", "paper_2d_swarm", 64, "fused"),
    ("paper_2d_swarm", "paper_2d_swarm", 1024, "fused"),
    ("paper_3d_surface", "paper_3d_surface", 1, "fused"),
    ("paper_3d_surface", "paper_3d_surface", 64, "fused"),
    ("paper_2d_swarm_noisy", "paper_2d_swarm_noisy", 64, "fused"),
    ("paper_2d_swarm_lossy", "paper_2d_swarm_lossy", 64, "fused"),
    ("paper_2d_swarm_lag", "paper_2d_swarm_lag", 64, "fused"),
    ("ellipse_2d", "ellipse_2d", 64, "fused"),
    ("gyre_2d", "gyre_2d", 64, "fused"),
    ("gyre_2d lost", "gyre_2d", 64, "lost"),
    ("paper_2d_swarm, staged", "paper_2d_swarm", 64, "staged"),
    ("paper_3d_curve (staged)", "paper_3d_curve", 64, "staged"),
    ("vector_env paper_2d_swarm", "paper_2d_swarm", 1024, "vector"),
]


def world_step_call(scenario: str, envs: int, speed: float, fused: bool = True, shift: float = 0.0, **overrides):
    """A world of ``envs`` envs of ``scenario`` (with the flat ``overrides``) and ``call(i)``, one
    ``step`` + ``observe`` with Gaussian velocities of std ``speed``, back and forth (odd calls
    undo even ones, so nobody drifts out of the domain); ``shift`` moves every agent that far
    along x after the reset."""
    import numpy as np

    from swarm_env import World, make_config

    world = World(make_config(scenario, max_cycles=10**9, **overrides), envs)
    world.fused = fused
    world.reset(seed=0)
    world.positions[..., 0] += shift
    a = np.random.default_rng(0).normal(0.0, speed, world.positions.shape)
    actions = [a, -a]

    def call(i: int) -> None:
        world.step(actions[i & 1])
        world.observe()

    return world, call


def best_time(call, clock, seconds: float) -> float:
    """Seconds per ``call(i)``: after a warm-up (numba compiles or loads its cache on first use),
    as many calls as take ``seconds``, timed 7 times by ``clock``; the fastest."""
    for i in range(30):
        call(i)
    calls, start = 1, time.perf_counter()
    while time.perf_counter() - start < seconds:
        call(calls)
        calls += 1
    best = float("inf")
    for _ in range(7):
        start = clock()
        for i in range(calls):
            call(i)
        best = min(best, (clock() - start) / calls)
    return best


def _child(cpu_clock: bool, rows: list[str]) -> None:
    import numpy as np

    import swarm_env

    clock = time.thread_time if cpu_clock else time.perf_counter
    out = {}
    for label, scenario, envs, how in ROWS:
        if rows and label not in rows:
            continue
        if how == "vector":
            env = swarm_env.vector_env(scenario, num_envs=envs, max_cycles=10**9)
            env.reset()
            a = np.random.default_rng(0).uniform(-0.3, 0.3, (env.num_envs,) + env.action_space.shape)
            actions = [a.astype(np.float32), -a.astype(np.float32)]

            def call(i: int, env=env, actions=actions) -> None:
                env.step(actions[i & 1])
        else:
            _, call = world_step_call(scenario, envs, 0.5, fused=how != "staged", shift=1.5 if how == "lost" else 0.0)
        out[f"{label}, E = {envs}"] = best_time(call, clock, 0.05)
    print(json.dumps(out))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.paired_step", description=__doc__.splitlines()[0])
    parser.add_argument("--base", required=True, help="checkout of the old code")
    parser.add_argument("--new", required=True, help="checkout of the new code")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--threads", type=int, default=0, help="NUMBA_NUM_THREADS for both (0: numba's default)")
    parser.add_argument("--rows", default="", help="comma-separated row labels to time (default every row)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    rows = [r for r in args.rows.split(",") if r]
    unknown = sorted(set(rows) - {label for label, *_ in ROWS})
    if unknown:
        parser.error(f"argument --rows: unknown row(s) {unknown}; the rows are {sorted({label for label, *_ in ROWS})}")
    if args.child:
        _child(cpu_clock=args.threads == 1, rows=rows)
        return 0
    results: dict[str, list[dict[str, float]]] = {"base": [], "new": []}
    cache = os.environ.get("TMPDIR", "/tmp")
    for r in range(args.rounds):
        for label in ("base", "new") if r % 2 == 0 else ("new", "base"):
            env = {**os.environ, "PYTHONPATH": getattr(args, label), "NUMBA_CACHE_DIR": f"{cache}/paired-numba-{label}"}
            if args.threads:
                env["NUMBA_NUM_THREADS"] = str(args.threads)
            # this file run as a script, so that swarm_env comes from the checkout on PYTHONPATH
            cmd = [sys.executable, os.path.abspath(__file__), "--child", "--base", "", "--new", "",
                   "--threads", str(args.threads), "--rows", args.rows]
            done = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=cache)
            if done.returncode:
                raise SystemExit(f"{label} failed:\n{done.stderr}")
            results[label].append(json.loads(done.stdout.strip().splitlines()[-1]))
    clock = "thread CPU time, 1 thread" if args.threads == 1 else f"wall time, threads {args.threads or 'default'}"
    print(f"{args.rounds} alternating rounds ({clock}); us per step: median over rounds, and the fastest round\n")
    print("| row | base | new | new / base | fastest base | fastest new | new / base |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for key in results["base"][0]:
        b = statistics.median(x[key] for x in results["base"]) * 1e6
        n = statistics.median(x[key] for x in results["new"]) * 1e6
        bf = min(x[key] for x in results["base"]) * 1e6
        nf = min(x[key] for x in results["new"]) * 1e6
        print(f"| {key} | {b:.1f} | {n:.1f} | {n / b:.3f} | {bf:.1f} | {nf:.1f} | {nf / bf:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
