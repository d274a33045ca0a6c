"""Where the gyre's agents go: ``python gyre_start.py SPEC [SPEC ...]`` from a clone.

A diagnostic, not a benchmark: each policy (the specs of :func:`agents.backends.make_any_policy`)
runs ``gyre_2d`` on 4 envs reset with seed 5 (not the benchmark's seeds), start jitter 0.05, and
every ``--every`` steps this prints, over the living agents of all envs:

| column | meaning |
| --- | --- |
| ``alive`` | living agents an env (25 at the start; an agent that leaves the domain is removed) |
| ``error`` | median relative error |
| ``inside``, ``outside`` | share with a relative error above 50%, on the blob's side of the level (``C > C0``) and off it |
| ``grad outside`` | median ``abs(grad C)`` of those outside: the carried blob is a ``tanh`` profile, flat away from its edge (about 11 on the boundary) |
| ``nearest`` | median distance to the nearest agent |
"""

import argparse

import numpy as np

from agents.backends import make_any_policy
from swarm_env.scenarios import make_config
from swarm_env.world import World

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("policies", nargs="+")
p.add_argument("--scenario", default="gyre_2d")
p.add_argument("--steps", default="0,10,20,40,60,100,200,400,600,800,999")
args = p.parse_args()
steps = {int(s) for s in args.steps.split(",")}
print("| policy | step | alive | error | inside | outside | grad outside | nearest |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for spec in args.policies:
    world = World(make_config(args.scenario, start_jitter=0.05), num_envs=4)
    world.reset(seed=5)
    policy = make_any_policy(spec, world, seed=5)
    for t in range(max(steps) + 1):
        if t in steps:
            a = world.alive
            s = world.sensing
            err, above = s.relative_error[a], (s.c - s.sample.level)[a] > 0
            out = (err > 0.5) & ~above
            grad = np.linalg.norm(s.grad_c[a][out], axis=-1)
            print(f"| {spec} | {t} | {a.sum(1).mean():.1f} | {100 * np.median(err):.1f}% | {100 * np.mean((err > 0.5) & above):.0f}% "
                  f"| {100 * np.mean(out):.0f}% | {f'{np.median(grad):.0e}' if out.any() else '-'} "
                  f"| {np.median(s.prox_dist[..., 0][a]):.3f} |")
        world.step(policy.act_batch(world.observe()))
