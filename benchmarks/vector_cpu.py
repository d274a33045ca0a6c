"""The SB3 vector env's step at E = 1024 in wall time and in the process's CPU time.

``python -m benchmarks.vector_cpu [--threads T]`` prints both, median of 5 runs of 100 steps.
CPU time (user + system, all threads) barely moves when other tenants load the machine, so it is
the figure to compare between two Python environments (for instance the plain one and the
``benchmarl`` one, ``docs/guides/frameworks.md``); wall time shows what the threads cost when they wait.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import time

import numpy as np


def measure(num_envs: int = 1024, steps: int = 100, repeats: int = 5) -> dict[str, float]:
    """Median wall and CPU milliseconds per step of ``swarm_env.vector_env`` at ``num_envs``."""
    import swarm_env

    venv = swarm_env.vector_env("paper_2d_swarm", num_envs=num_envs, max_cycles=10**9)
    venv.reset()
    actions = np.zeros((venv.num_envs, 2), np.float32)
    for _ in range(20):  # warm up
        venv.step(actions)
    walls, cpus = [], []
    for _ in range(repeats):
        r0, t0 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
        for _ in range(steps):
            venv.step(actions)
        r1, t1 = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
        walls.append(1e3 * (t1 - t0) / steps)
        cpus.append(1e3 * ((r1.ru_utime + r1.ru_stime) - (r0.ru_utime + r0.ru_stime)) / steps)
    return {"wall_ms": statistics.median(walls), "cpu_ms": statistics.median(cpus)}


def main(argv: list[str] | None = None) -> int:
    import numba
    import torch

    from swarm_env.argtypes import positive_int

    parser = argparse.ArgumentParser(prog="python -m benchmarks.vector_cpu", description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=positive_int, default=None, help="torch and numba threads (default: theirs)")
    parser.add_argument("--num-envs", type=positive_int, default=1024)
    args = parser.parse_args(argv)
    if args.threads is not None:
        torch.set_num_threads(args.threads)
        numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    r = measure(args.num_envs)
    print(
        f"{sys.prefix}: torch {torch.__version__}, numba threads {numba.get_num_threads()} "
        f"({numba.threading_layer()}), E={args.num_envs}: "
        f"wall {r['wall_ms']:.2f} ms/step, cpu {r['cpu_ms']:.2f} ms/step"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
