"""The agents behind the tail: in the worst EPISODES-episode validation runs of a world (the runs'
validation seeds, never the benchmark's), the agent that ends farthest from the boundary, with
its relative error, its distance from the origin (the paper field's centre), its speed, its nearest neighbour (in
``min_distance``) and the swarm's mean error at steps 0-1000. ``python tail_agents.py fault_lag
pretrained:generalist_2d 64`` from a clone prints the rows of ``tail.md``'s last section."""

import sys

import numpy as np

from agents import pretrained
from agents.backends import make_any_policy
from agents.runs import RunConfig, run_config
from agents.world_mix import validation_world
from swarm_env.episodes import run_episodes
from swarm_env.world import World

label, spec, episodes = sys.argv[1], sys.argv[2], int(sys.argv[3])
run = RunConfig.of({**run_config(pretrained.directory("generalist_2d_imitation")), "eval_episodes": episodes})
config = validation_world(run, label)
world = World(config, episodes)
r = run_episodes(world, make_any_policy(spec, world), seed=run.eval_seed)
error = np.where(r.alive, r.relative_error, np.nan)  # (T + 1, E, N)
steps = [0, 5, 10, 20, 50, 100, 200, 400, 700, 1000]
print(f"`{label}`, `{spec}`, steps {steps}:")
print()
print("| episode, agent | its error (%) | distance from the origin | speed | nearest neighbour / min_distance | swarm mean error (%) |")
print("| --- | --- | --- | --- | --- | --- |")
for e in np.argsort(-np.nanmax(error[-1], axis=1))[:2]:
    a = int(np.nanargmax(error[-1, e]))
    pos = r.positions[:, e]
    speed = np.linalg.norm(np.diff(pos[:, a], axis=0), axis=-1) / config.dt
    gaps = np.linalg.norm(pos[:, a, None, :] - pos, axis=-1)
    gaps[:, a] = np.inf
    cells = [[round(100 * float(error[s, e, a]), 1) for s in steps], [round(float(np.linalg.norm(pos[s, a])), 2) for s in steps],
             [round(float(speed[min(s, len(speed) - 1)]), 2) for s in steps],
             [round(float(gaps[s].min() / config.min_distance), 1) for s in steps],
             [round(100 * float(np.nanmean(error[s, e])), 1) for s in steps]]
    print(f"| {e}, {a} | " + " | ".join(", ".join(f"{x:g}" for x in c) for c in cells) + " |", flush=True)
