"""Where a policy's mean error comes from: ``python -m agents.approach SPEC [SPEC ...] --task NAME``.

A diagnostic, not a benchmark. The benchmark's score is each episode's ``mean_error``: the
relative error averaged over every living agent and every step (``agents.benchmark.run``). On
the paper's tasks most of it is the approach, so two policies that hold the boundary alike can
differ by their slowest agents. This runs each policy (the specs of
:func:`agents.backends.make_any_policy`) on a benchmark task's scenario and overrides, reset with
``seed`` (by default the calibration pilot's, not the benchmark's), and splits the mean error:

| figure | meaning |
| --- | --- |
| ``mean_error`` | the episode's mean error, mean over episodes (the benchmark's metric) |
| ``share`` | per phase of the episode (:data:`PHASES`), that phase's part of ``mean_error``: the phases' parts sum to it |
| ``median_at``, ``off_at`` | at each step of :data:`READ_AT`, the median agent's error, and the agents more than :data:`OFF` off, per episode |
| ``reversing`` | of the agent-steps more than :data:`OFF` off from step 50 on, the share whose step reverses the one before (cosine below -0.9, both steps longer than half the largest): an agent in a two-step cycle |

Errors are relative, as everywhere (PAPER_NOTES item 8).
"""

from __future__ import annotations

import argparse
import warnings
from typing import Any

import numpy as np

from agents.backends import make_any_policy
from agents.benchmark.tasks import PILOT_SEED, TASKS
from swarm_env.episodes import run_episodes
from swarm_env.scenarios import make_config
from swarm_env.world import World

#: the episode's phases, as ``(name, first step, last step + 1)``; None ends at the half or the end
PHASES = (("0-25", 0, 25), ("25-100", 25, 100), ("100-half", 100, "half"), ("second half", "half", None))
#: the steps the median and the agents off are read at
READ_AT = (25, 50, 100, 200)
#: an agent is off when its relative error is above this
OFF = 0.05
#: an agent is reversing from this step on (:func:`reversing_share`)
REVERSING_FROM = 50


def _bound(x: int | str | None, steps: int) -> int:
    return steps // 2 if x == "half" else (steps if x is None else min(int(x), steps))


def reversing_share(positions: np.ndarray, off: np.ndarray) -> float:
    """Of the agent-steps marked ``off`` ``(T, E, N)``, the share whose displacement reverses the
    previous one (module table); ``positions`` is ``(T + 1, E, N, dim)``."""
    d = np.diff(positions, axis=0)  # (T, E, N, dim)
    prev, this = d[:-1], d[1:]
    length = np.linalg.norm(d, axis=-1)
    big = 0.5 * np.nanmax(length) if length.size else 0.0
    cos = (prev * this).sum(-1) / np.maximum(length[:-1] * length[1:], 1e-12)
    rev = (cos < -0.9) & (length[:-1] > big) & (length[1:] > big)
    mask = off[1:]
    return float(rev[mask].mean()) if mask.any() else 0.0


def approach(spec: str, task: str = "swarm_n25", num_envs: int = 8, seed: int = PILOT_SEED) -> dict[str, Any]:
    """The figures of the module table for policy ``spec`` on benchmark task ``task``."""
    tasks = {t.name: t for t in TASKS}
    if task not in tasks:
        raise ValueError(f"unknown task {task!r}; expected one of the benchmark's: {', '.join(sorted(tasks))}")
    config = make_config(tasks[task].scenario, **tasks[task].overrides)
    world = World(config, num_envs=num_envs)
    run = run_episodes(world, make_any_policy(spec, world, seed=seed), seed=seed)
    err = np.where(run.alive[1:], run.relative_error[1:], np.nan)  # (T, E, N): after each step
    steps = err.shape[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # an env whose agents all left has no error
        per_step = np.nanmean(err, axis=2)  # (T, E)
        mean_error = np.nanmean(per_step, axis=0)  # (E,)
        share = {name: float(np.nanmean(np.nansum(per_step[_bound(a, steps):_bound(b, steps)], axis=0) / steps))
                 for name, a, b in PHASES}
        median_at = {s: float(np.nanmedian(err[s - 1])) for s in READ_AT if s <= steps}
    off_at = {s: float((err[s - 1] > OFF).sum() / num_envs) for s in READ_AT if s <= steps}
    late_off = err > OFF
    late_off[:REVERSING_FROM] = False
    return {"mean_error": float(np.nanmean(mean_error)), "share": share, "median_at": median_at, "off_at": off_at,
            "reversing": reversing_share(run.positions, late_off), "steps": steps}


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.approach``: the module table's figures of each policy on ``--task``, as a markdown table."""
    p = argparse.ArgumentParser(prog="python -m agents.approach", description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="+", help="policy specs, e.g. pretrained:generalist_2d snake")
    p.add_argument("--task", default="swarm_n25", help="a benchmark task (swarm-env benchmark --list)")
    p.add_argument("--num-envs", type=int, default=8)
    p.add_argument("--seed", type=int, default=PILOT_SEED)
    args = p.parse_args(argv)
    if args.num_envs < 1:
        p.error(f"argument --num-envs: must be a positive int, got {args.num_envs}")
    rows = []
    for spec in args.policies:
        try:
            rows.append((spec, approach(spec, args.task, args.num_envs, args.seed)))
        except ValueError as exc:
            p.error(str(exc))
    phases = [name for name, _, _ in PHASES]
    reads = list(rows[0][1]["median_at"])
    print(f"{args.task}, {args.num_envs} episodes, seed {args.seed}: the mean error's part per phase of steps, "
          f"the median agent's error and the agents more than {OFF:.0%} off per episode at steps {reads}")
    print("| policy | mean error | " + " | ".join(phases) + " | median | off | reversing |")
    print("| --- | --- | " + " | ".join("---" for _ in phases) + " | --- | --- | --- |")
    for spec, f in rows:
        print(f"| {spec} | {100 * f['mean_error']:.2f}% | " + " | ".join(f"{100 * f['share'][k]:.2f}%" for k in phases)
              + " | " + ", ".join(f"{100 * v:.2f}%" for v in f["median_at"].values())
              + " | " + ", ".join(f"{v:.1f}" for v in f["off_at"].values()) + f" | {100 * f['reversing']:.0f}% |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
