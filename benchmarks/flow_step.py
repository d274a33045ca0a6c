"""The flow-carried field's cost per agent-step beside the paper field's (issue 17's bench row).

``python -m benchmarks.flow_step [--threads 1] [-o key=value ...]`` times ``World.step`` +
``observe`` on ``paper_2d_swarm`` (the fused step) and on ``gyre_2d`` (the puff field carried by
the double gyre, and the level-set target; the fused ``"puffs"`` schedule) at E = 1 and E = 64, in this process,
and prints microseconds per agent-step and their ratio. ``-o`` overrides a keyword of ``gyre_2d``
only (``-o newton_steps=1``, ``-o puff_spacing=0.1``: what the cost would be with fewer Newton
steps or puffs). :func:`measure` returns the same figures as a dict (``swarm-env bench`` shows
them as its flow row).

A gyre step advances the 37 puffs by one RK4 step (compiled, :mod:`swarm_env.kernels.carried`;
envs in lockstep share it) and sums all 37 puffs at every agent twice: at the agent (its own
``C``, which is also the first Newton iterate) and after the first of the level-set target's two
Newton steps (which gives the tangent), against 4 bumps twice for the paper field. Per round:
the fastest of 7 timings after a warm-up; with ``threads=1`` numba runs one thread and the clock
is the thread's CPU time (steadiest on a shared machine), else wall time with numba's default
threads. The figures are in ``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

#: ``(scenario, envs)`` timed, paper field first.
ROWS = [("paper_2d_swarm", 1), ("gyre_2d", 1), ("paper_2d_swarm", 64), ("gyre_2d", 64)]


def _time_rows(cpu_clock: bool, overrides: dict | None = None) -> dict[str, float]:
    from benchmarks.paired_step import best_time, world_step_call

    clock = time.thread_time if cpu_clock else time.perf_counter
    out = {}
    for scenario, envs in ROWS:
        world, call = world_step_call(scenario, envs, 0.05, **((overrides or {}) if scenario == "gyre_2d" else {}))
        out[f"{scenario}, E = {envs}"] = best_time(call, clock, 0.1) * 1e6 / (envs * world.n_agents)
    return out


def measure(threads: int | None = None, overrides: dict | None = None) -> dict[str, float]:
    """Microseconds per agent-step of each of :data:`ROWS` (keys ``"<scenario>, E = <envs>"``),
    and ``"gyre_2d / paper_2d_swarm, E = <envs>"``, their ratio. ``threads``: NUMBA_NUM_THREADS
    of a child process that does the timing (1: thread CPU time); None: this process, wall time.
    ``overrides``: flat keywords of ``gyre_2d`` (numbers or strings)."""
    if threads is None:
        out = _time_rows(cpu_clock=False, overrides=overrides)
    else:
        env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
        opts = [a for k, v in (overrides or {}).items() for a in ("-o", f"{k}={v}")]
        done = subprocess.run([sys.executable, "-m", "benchmarks.flow_step", "--child", "--threads", str(threads), *opts],
                              env=env, capture_output=True, text=True, check=True)
        out = json.loads(done.stdout.strip().splitlines()[-1])
    for envs in sorted({e for _, e in ROWS}):
        out[f"gyre_2d / paper_2d_swarm, E = {envs}"] = out[f"gyre_2d, E = {envs}"] / out[f"paper_2d_swarm, E = {envs}"]
    return out


def main(argv: list[str] | None = None) -> int:
    from agents.runs import add_key_value_option, parsed_overrides

    parser = argparse.ArgumentParser(prog="python -m benchmarks.flow_step", description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=0, help="NUMBA_NUM_THREADS (0: numba's default, this process)")
    add_key_value_option(parser, "-o", "--override", help="a keyword of gyre_2d (repeatable), e.g. -o newton_steps=1")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    overrides = parsed_overrides(parser, "-o", args.override)
    if args.child:
        print(json.dumps(_time_rows(cpu_clock=args.threads == 1, overrides=overrides)))
        return 0
    figures = measure(args.threads or None, overrides)
    clock = "thread CPU time, 1 thread" if args.threads == 1 else f"wall time, threads {args.threads or 'default'}"
    print(f"us per agent-step ({clock}){', gyre_2d with ' + str(overrides) if overrides else ''}\n")
    print("| envs | paper_2d_swarm (fused) | gyre_2d (carried, level set) | ratio |")
    print("| --- | --- | --- | --- |")
    for envs in sorted({e for _, e in ROWS}):
        p, g = figures[f"paper_2d_swarm, E = {envs}"], figures[f"gyre_2d, E = {envs}"]
        print(f"| {envs} | {p:.2f} | {g:.2f} | {g / p:.1f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
