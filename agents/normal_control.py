"""How a policy steers across the boundary: ``python -m agents.normal_control SPEC [SPEC ...]``.

A diagnostic of the hold, not a benchmark. It runs each policy (the specs of
:func:`agents.backends.make_any_policy`) on ``num_envs`` envs of a 2D scenario reset with
``seed``, and over every living agent of the second half of the episode reads the velocity along
the agent's normal ``n`` of the ``gradient`` frames (:func:`swarm_env.frames.gradient_frame`:
``grad(C - C0) / abs(grad(C - C0))``, ``grad C`` alone where the world has no ``grad C0`` block)
against its own error ``e = C - C0``:

| figure | meaning |
| --- | --- |
| ``mean``, ``spread`` | mean and standard deviation of ``v . n`` |
| ``near`` | mean ``v . n`` where ``abs(e) < 0.002``, and ``near_share``, the share of agent-steps there |
| ``below``, ``above`` | mean ``v . n`` where ``e`` is in ``[-0.013, -0.004]`` and in ``[0.005, 0.013]``, and their shares |
| ``median_abs_error`` | median of ``abs(e)`` |

A proportional control makes ``below`` and ``above`` small and of opposite signs; a relay (the
same speed whatever the error's size) makes them large (:doc:`/guides/generalist`).
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from agents.backends import make_any_policy
from swarm_env.frames import gradient_frame
from swarm_env.scenarios import make_config
from swarm_env.world import World

#: the bands of ``e = C - C0`` the figures are read in (module table)
NEAR = 0.002
BELOW = (-0.013, -0.004)
ABOVE = (0.005, 0.013)


def normal_control(spec: str, scenario: str = "paper_2d_swarm", num_envs: int = 4, seed: int = 11,
                   steps: int | None = None, **overrides: Any) -> dict[str, float]:
    """The figures of the module table for policy ``spec`` on ``scenario`` (``steps``: the
    episode's ``max_cycles`` unless given; the figures read its second half)."""
    config = make_config(scenario, **overrides)
    if config.dim != 2:
        raise ValueError(f"normal_control reads 2D worlds, {scenario!r} is {config.dim}D")
    world = World(config, num_envs=num_envs)
    world.reset(seed=seed)
    policy = make_any_policy(spec, world, seed=seed)
    steps = world.config.max_cycles if steps is None else steps
    velocity_n, error = [], []
    for t in range(steps):
        obs = world.observe()
        v = policy.act_batch(obs)
        if t >= steps // 2:
            n = gradient_frame(obs, world.layout)
            e = obs[..., world.layout["C"]][..., 0] - obs[..., world.layout["C0"]][..., 0]
            velocity_n.append((v * n).sum(-1)[world.alive])
            error.append(e[world.alive])
        world.step(v)
    vn, e = np.concatenate(velocity_n), np.concatenate(error)
    bands = {"near": np.abs(e) < NEAR, "below": (e >= BELOW[0]) & (e <= BELOW[1]), "above": (e >= ABOVE[0]) & (e <= ABOVE[1])}
    out = {"mean": float(vn.mean()), "spread": float(vn.std()), "median_abs_error": float(np.median(np.abs(e)))}
    for name, mask in bands.items():
        out[name] = float(vn[mask].mean()) if mask.any() else float("nan")
        out[f"{name}_share"] = float(mask.mean())
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.normal_control``: the module table's figures of each policy, as a markdown table."""
    p = argparse.ArgumentParser(prog="python -m agents.normal_control", description=__doc__.splitlines()[0])
    p.add_argument("policies", nargs="+", help="policy specs, e.g. pretrained:generalist_2d snake")
    p.add_argument("--scenario", default="paper_2d_swarm")
    p.add_argument("--num-envs", type=int, default=4)
    p.add_argument("--seed", type=int, default=11)
    args = p.parse_args(argv)
    print(f"| policy | mean | spread | abs(e) < {NEAR:g} | e in [{BELOW[0]:g}, {BELOW[1]:g}] | e in [{ABOVE[0]:g}, {ABOVE[1]:g}] "
          "| median abs(e) |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for spec in args.policies:
        f = normal_control(spec, args.scenario, args.num_envs, args.seed)
        print(f"| {spec} | {f['mean']:+.2f} | {f['spread']:.2f} | {f['near']:+.2f} ({100 * f['near_share']:.1f}%) "
              f"| {f['below']:+.2f} ({100 * f['below_share']:.1f}%) | {f['above']:+.2f} ({100 * f['above_share']:.1f}%) "
              f"| {f['median_abs_error']:.4f} |")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
