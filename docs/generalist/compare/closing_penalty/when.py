"""When the collisions of a task happen: ``python when.py TASK RUN [RUN ...]`` prints, for each
run's final model, the collisions an episode (the benchmark's count, agents closer than
``min_distance``) in steps 5-15, 15-50, 50-200 and 200-1000 of the ``swarm`` or ``faults`` task
``TASK``, over 8 episodes on seed 12345 (not the benchmark's)."""

import sys

import numpy as np

from agents.benchmark.tasks import suite_tasks
from agents.metrics import rollout
from agents.policies import load_policy
from swarm_env import make_config
from swarm_env.world import World

task = {t.name: t for s in ("swarm", "faults") for t in suite_tasks(s)}[sys.argv[1]]
cfg = make_config(task.scenario, **task.overrides)
edges = [5, 15, 50, 200, 1000]
for run in sys.argv[2:]:
    policy = load_policy(run, World(cfg, 1).layout, which="last")
    collisions = np.asarray(rollout(cfg, policy, 8, seed=12345).collisions)  # (steps + 1, episodes)
    per = [collisions[a:b].sum() / collisions.shape[1] for a, b in zip(edges[:-1], edges[1:])]
    print(run, "steps 5-15, 15-50, 50-200, 200-1000:", [round(float(x), 2) for x in per])
