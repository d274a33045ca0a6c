"""Is a policy's curve error an offset or a wobble? ``python curve_offset.py SPEC [SPEC ...]`` from a clone.

A diagnostic, not a benchmark: each policy (the specs of :func:`agents.backends.make_any_policy`)
runs ``paper_3d_curve`` on 4 envs reset with seed 5 (not the benchmark's seeds), start jitter
0.05, and this prints, over the second half of the episode:

| column | meaning |
| --- | --- |
| ``mean`` | mean relative error over every agent and step |
| ``spread in time`` | each agent's standard deviation over the steps, averaged over agents (a wobble) |
| ``worst agent`` | the largest of the agents' mean errors (an offset that differs between agents) |
| ``by quarter`` | the mean error in each quarter of the episode |
"""

import sys

from agents.backends import make_any_policy
from swarm_env.episodes import run_episodes
from swarm_env.scenarios import make_config
from swarm_env.world import World

print("| policy | mean | spread in time | worst agent | by quarter |")
print("| --- | --- | --- | --- | --- |")
for spec in sys.argv[1:]:
    world = World(make_config("paper_3d_curve", start_jitter=0.05), num_envs=4)
    steps = world.config.max_cycles
    e = run_episodes(world, make_any_policy(spec, world, seed=5), seed=5).relative_error[:steps]  # (T, E, N), before each step
    late = e[steps // 2:]
    quarters = ", ".join(f"{100 * e[i * steps // 4:(i + 1) * steps // 4].mean():.2f}%" for i in range(4))
    print(f"| {spec} | {100 * late.mean():.2f}% | {100 * late.std(axis=0).mean():.2f}% | "
          f"{100 * late.mean(axis=0).max():.2f}% | {quarters} |")
