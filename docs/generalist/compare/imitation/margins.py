"""The teachers' shield margin, measured: a scripted law behind the separation shield at margins
2, 3, 4 and 6 (``keep = margin * min_distance``) on validation worlds of the 2D generalist (8
episodes each, the runs' validation seeds, never the benchmark's). ``python margins.py
fault_lag,swarm_n25 snake`` and ``python margins.py gyre,random_gyre gradient-tangent`` from a clone
print the rows of ``margins.md``: under actuation lag the margin that keeps the snake apart is 4,
which ``--margin lag=4`` of :mod:`agents.imitation` gives its teachers."""

import sys

from agents import pretrained
from agents.backends import make_any_policy
from agents.runs import RunConfig, evaluate_on, run_config
from agents.shield import shielded
from agents.world_mix import validation_world
from swarm_env.world import World

run = RunConfig.of({**run_config(pretrained.directory("generalist_2d_imitation")), "eval_episodes": 8})
print("| world | law | margin | mean error | collisions from step 5 |")
print("| --- | --- | --- | --- | --- |")
for label in sys.argv[1].split(","):
    world_config = validation_world(run, label)
    for law in sys.argv[2].split(","):
        for margin in (2.0, 3.0, 4.0, 6.0):
            world = World(world_config, 1)
            row = evaluate_on(shielded(make_any_policy(law, world), world, margin), world_config, run, None)
            print(f"| `{label}` | `{law}` | {margin:g} | {100 * row['mean_error']:.2f}% | {row['collisions_after_5']:.2f} |", flush=True)
