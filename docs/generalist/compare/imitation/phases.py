"""Where in an episode the mean error comes from: each policy's swarm mean error over the steps
0-25, 25-50, 50-100, 100-200, 200-400 and 400 to the end of the validation worlds of the 2D
generalist (8 episodes each, the runs' validation seeds, never the benchmark's), and in the
second half the mean and the worst agent at any step. ``python phases.py swarm_n10,swarm_n25
snake+shield pretrained:generalist_2d pretrained:generalist_2d_stage2`` from a clone prints the
rows of ``phases.md``."""

import sys

import numpy as np

from agents import pretrained
from agents.backends import make_any_policy
from agents.metrics import rollout
from agents.runs import RunConfig, run_config
from agents.world_mix import validation_world
from swarm_env.world import World

run = RunConfig.of({**run_config(pretrained.directory("generalist_2d_imitation")), "eval_episodes": 8})
CUTS = (0, 25, 50, 100, 200, 400)
print("| world | policy | " + " | ".join(f"steps {a}-{b}" for a, b in zip(CUTS, (*CUTS[1:], "end"))) +
      " | second half: mean, worst agent |")
print("| --- " * (len(CUTS) + 3) + "|")
for label in sys.argv[1].split(","):
    world_config = validation_world(run, label)
    for spec in sys.argv[2:]:
        r = rollout(world_config, make_any_policy(spec, World(world_config, 1)), run.eval_episodes, run.eval_seed)
        mean, worst = np.asarray(r.mean_error), np.asarray(r.max_error)  # (T + 1, E): swarm mean and worst agent
        half = len(mean) // 2
        ends = (*CUTS[1:], len(mean))
        cells = [f"{100 * np.nanmean(mean[a:b]):.2f}%" for a, b in zip(CUTS, ends)]
        print(f"| `{label}` | `{spec}` | " + " | ".join(cells) +
              f" | {100 * np.nanmean(mean[half:]):.2f}%, {100 * np.nanmax(worst[half:]):.1f}% |", flush=True)
