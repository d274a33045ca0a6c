"""Room on the boundary: ``python -m agents.spacing SPEC [SPEC ...] --scenario gyre_2d``.

A diagnostic of the hold, not a benchmark. A swarm that sits on its boundary and keeps its
distance needs a boundary long enough for all of it. This reads how much room there is and how
close a policy's agents are.

Each policy (the specs of :func:`agents.backends.make_any_policy`) runs on ``num_envs`` envs of
a 2D scenario reset with ``seed``. It reports:

| figure | meaning |
| --- | --- |
| ``fair_spacing_min``, ``fair_spacing_median`` | the boundary's length over the living agents (the nearest distance if they were spread evenly on it), read every ``every`` steps, smallest and median over envs and reads |
| ``below_separation`` | share of those reads where the fair spacing is below ``separation`` (the reward's ``separation_distance``): there a swarm on the boundary pays the separation ramp |
| ``below_min_distance`` | share where it is below the world's ``min_distance``: no swarm of that size can sit on the boundary without colliding |
| ``nearest_median``, ``nearest_p10`` | median and 10th percentile of each living agent's nearest-agent distance over the last ``window`` steps (``inf``: no agent within ``sensing_radius``) |
| ``error_median`` | median relative error over the same agent-steps |

The length is ``2 pi R(t)`` for a 2D circle target, and the contour length ``boundary_length``
of :mod:`swarm_env.components` for a level set (one of its grid cells is the resolution). Other
targets are refused by name.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from agents.backends import make_any_policy
from swarm_env.scenarios import make_config
from swarm_env.targets import CircleTarget, LevelSetTarget
from swarm_env.world import World


def boundary_length(world: World) -> np.ndarray:
    """The length of each env's boundary ``(E,)`` (module docstring), or ``ValueError`` naming a
    target whose length this module cannot read."""
    target = world.target
    if world.dim == 2 and type(target) is CircleTarget:
        return 2.0 * np.pi * target.radius_at(world.t)
    if world.dim == 2 and isinstance(target, LevelSetTarget):
        return world.metrics()["boundary_length"]
    raise ValueError(f"spacing reads 2D circle and level-set targets; {world.config.name!r} has a "
                     f"{world.dim}D {type(target).__name__}")


def spacing(spec: str, scenario: str = "gyre_2d", num_envs: int = 4, seed: int = 5, separation: float = 0.1,
            window: int = 300, every: int = 50, **overrides: Any) -> dict[str, float]:
    """The figures of the module table for policy ``spec`` on ``scenario`` (``overrides`` on its
    config, e.g. ``start_jitter``)."""
    world = World(make_config(scenario, **overrides), num_envs=num_envs)
    world.reset(seed=seed)
    boundary_length(world)  # refuse a target it cannot read before running the policy
    policy = make_any_policy(spec, world, seed=seed)
    steps = world.config.max_cycles
    fair, nearest, error = [], [], []
    for t in range(steps):
        if t % every == 0:
            living = world.alive.sum(axis=1)
            fair.append((boundary_length(world) / np.maximum(living, 1))[living > 1])
        if t >= steps - window:
            nearest.append(world.sensing.prox_dist[..., 0][world.alive])
            error.append(world.sensing.relative_error[world.alive])
        world.step(policy.act_batch(world.observe()))
    fair_all, near, err = np.concatenate(fair), np.concatenate(nearest), np.concatenate(error)
    return {
        "fair_spacing_min": float(fair_all.min()), "fair_spacing_median": float(np.median(fair_all)),
        "below_separation": float(np.mean(fair_all < separation)),
        "below_min_distance": float(np.mean(fair_all < world.config.min_distance)),
        "nearest_median": float(np.median(near)), "nearest_p10": float(np.percentile(near, 10)),
        "error_median": float(np.median(err)),
    }


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.spacing``: the module table's figures of each policy, as a markdown table."""
    p = argparse.ArgumentParser(prog="python -m agents.spacing", description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="+", help="policy specs, e.g. pretrained:generalist_2d gradient-tangent")
    p.add_argument("--scenario", default="gyre_2d")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=5)
    p.add_argument("--separation", type=float, default=0.1, help="the reward's separation_distance to compare with")
    p.add_argument("--start-jitter", type=float, default=None)
    args = p.parse_args(argv)
    overrides = {} if args.start_jitter is None else {"start_jitter": args.start_jitter}
    print(f"| policy | fair spacing: min, median | reads below {args.separation:g} | reads below min_distance "
          "| nearest agent: median, 10th percentile | median relative error |")
    print("| --- | --- | --- | --- | --- | --- |")
    for spec in args.policies:
        f = spacing(spec, args.scenario, args.num_envs, args.seed, args.separation, **overrides)
        print(f"| {spec} | {f['fair_spacing_min']:.3f}, {f['fair_spacing_median']:.3f} | {100 * f['below_separation']:.0f}% "
              f"| {100 * f['below_min_distance']:.0f}% | {f['nearest_median']:.3f}, {f['nearest_p10']:.3f} "
              f"| {100 * f['error_median']:.1f}% |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
