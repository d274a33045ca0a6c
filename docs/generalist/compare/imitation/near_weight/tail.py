"""The tail of the episodes on validation worlds: each policy's mean error over EPISODES episodes
of each world (the runs' validation seeds, never the benchmark's), its worst episode, and the
worst agent at the end. ``python tail.py 32 fault_failures,swarm_n25 pretrained:generalist_2d
ppo:docs/generalist/compare/imitation/link_order/recipe/seed_1@last`` from a clone prints the
rows of ``tail.md``."""

import sys

import numpy as np

from agents import pretrained
from agents.backends import make_any_policy
from agents.metrics import rollout
from agents.runs import RunConfig, run_config
from agents.world_mix import validation_world
from swarm_env.world import World

episodes = int(sys.argv[1])
run = RunConfig.of({**run_config(pretrained.directory("generalist_2d_imitation")), "eval_episodes": episodes})
print("| world | policy | mean error | worst episode | worst agent at the end: median, worst | episodes with an agent more than 5% off at the end |")
print("| --- | --- | --- | --- | --- | --- |")
for label in sys.argv[2].split(","):
    world_config = validation_world(run, label)
    for spec in sys.argv[3:]:
        r = rollout(world_config, make_any_policy(spec, World(world_config, 1)), episodes, run.eval_seed)
        per_episode = np.nanmean(np.asarray(r.mean_error)[1:], axis=0)
        worst_end = np.asarray(r.max_error)[-1]
        print(f"| `{label}` | `{spec}` | {100 * per_episode.mean():.3f}% | {100 * per_episode.max():.2f}% | "
              f"{100 * np.nanmedian(worst_end):.2f}%, {100 * np.nanmax(worst_end):.2f}% | {int((worst_end > 0.05).sum())} of {episodes} |",
              flush=True)
