"""Policies side by side on the same seed, as one animated GIF: ``python -m agents.side_by_side``.

``python -m agents.side_by_side --scenario paper_2d_swarm --policies snake,ppo:docs/rl/ppo_deepsets
--seed 12345 --out docs/rl/side_by_side.gif -o start_jitter=0.05`` runs each policy (the specs of
:func:`agents.backends.make_any_policy`) on one env reset with ``--seed`` (so every policy starts
from the same positions), records the episode with :func:`swarm_env.episodes.run_episodes`, and
draws ``--frames`` frames, one panel per policy, each titled with the policy, the time, the mean
and worst relative error of all agents then, and the closest pair.
"""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from agents.backends import make_any_policy
from agents.runs import add_key_value_option, parsed_overrides
from swarm_env.episodes import run_episodes
from swarm_env.scenarios import list_scenarios, make_config
from swarm_env.world import World


def side_by_side(scenario: str, policies: list[str], seed: int, out: str, frames: int = 40,
                 steps: int | None = None, **overrides: Any) -> str:
    """Write the GIF (see the module docstring) to ``out``; returns ``out``."""
    from swarm_env.render import Renderer, _pyplot, save_gif

    config = make_config(scenario, **overrides)
    records = []
    for spec in policies:
        world = World(config, num_envs=1)
        records.append((spec, run_episodes(world, make_any_policy(spec, world, seed=seed), seed=seed, steps=steps)))
    plt = _pyplot()
    images = []
    count = records[0][1].t.shape[0]
    for i in np.linspace(0, count - 1, frames).astype(int):
        fig, axes = plt.subplots(1, len(records), figsize=(3.6 * len(records), 3.6), dpi=80)
        for ax, (spec, rec) in zip(np.atleast_1d(axes), records):
            world = rec.world
            world.positions[:] = rec.positions[i]
            world.alive[:] = rec.alive[i]
            world.t[:] = rec.t[i]
            world._links = None
            world._sense()
            err = rec.relative_error[i][rec.alive[i]]
            pair = rec.metrics["min_pair_distance"][i, 0]
            title = f"{spec.split('/')[-1]}  t = {rec.t[i, 0]:.2f}\nmean {100 * err.mean():.2f}%, worst {100 * err.max():.2f}%, closest {pair:.3f}"
            Renderer(world).draw(ax, title=title)
        fig.tight_layout()
        images.append(Renderer(records[0][1].world).to_rgb(np.atleast_1d(axes)[0]))
        plt.close(fig)
    save_gif(images, out, fps=8)
    return out


def main(argv: list[str] | None = None) -> int:
    from swarm_env.argtypes import non_negative_int, positive_int

    p = argparse.ArgumentParser(prog="python -m agents.side_by_side", description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    p.add_argument("--policies", required=True, help="comma-separated policy specs, e.g. snake,ppo:DIR")
    p.add_argument("--seed", type=non_negative_int, default=12345)
    p.add_argument("--frames", type=positive_int, default=40)
    p.add_argument("--steps", type=positive_int, default=None)
    p.add_argument("--out", required=True)
    add_key_value_option(p, "--override", "-o", help="a WorldConfig field, e.g. start_jitter=0.05")
    args = p.parse_args(argv)
    overrides = parsed_overrides(p, "--override", args.override)
    print(side_by_side(args.scenario, args.policies.split(","), args.seed, args.out, args.frames, args.steps,
                       **overrides))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
