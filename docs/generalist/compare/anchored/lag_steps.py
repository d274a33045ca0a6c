"""When in an episode a model collides on a validation world.

``python lag_steps.py POLICY_DIR [WORLD [EPISODES [EVAL_SEED]]]`` from a clone runs the final
model of ``POLICY_DIR`` (``last/``, or the folder's own ``policy.json`` for a package model such as
``agents/pretrained/generalist_2d_imitation``) on ``EPISODES`` episodes (default 32) of the 2D
validation world ``WORLD`` (default ``fault_lag``) from ``EVAL_SEED`` (default 1 400 000), as the
pick measures it, and prints the collisions from step 5 (counted per agent) an episode with the
95% bootstrap interval of the mean (:func:`agents.benchmark.stats.mean_interval`), then by step
range. The guide's count for the start (70 of 78 in steps 5-80) is
``python lag_steps.py agents/pretrained/generalist_2d_imitation``.
"""

import sys
from pathlib import Path

from agents.benchmark.stats import mean_interval
from agents.metrics import rollout
from agents.policies import load_policy
from agents.runs import RunConfig, run_config, set_threads
from agents.world_mix import validation_world
from swarm_env.world import World

argv = sys.argv[1:]
if not 1 <= len(argv) <= 4:
    raise SystemExit(f"usage: python lag_steps.py POLICY_DIR [WORLD [EPISODES [EVAL_SEED]]] (got {len(argv)} arguments)")
run, world = argv[0], argv[1] if len(argv) > 1 else "fault_lag"
episodes, eval_seed = (int(argv[2]) if len(argv) > 2 else 32), (int(argv[3]) if len(argv) > 3 else 1_400_000)
which = "last" if (Path(run) / "last").is_dir() else "best"
set_threads(1)
config = RunConfig.of({**run_config(run), "train_mix": "generalist_2d", "eval_episodes": episodes, "eval_seed": eval_seed})
world_config = validation_world(config, world)
r = rollout(world_config, load_policy(run, World(world_config, 1).layout, which=which), episodes, config.eval_seed)
per_step, per_episode = r.collisions[5:].sum(axis=1), r.collisions[5:].sum(axis=0)
edges = [5, 10, 20, 40, 80, 160, 320, len(r.collisions)]
ci = mean_interval(per_episode)
print(f"{world}, {episodes} episodes from {eval_seed}: {per_step.sum():g} collisions from step 5 "
      f"({per_step.sum() / episodes:.2f} an episode, 95% interval [{ci.low:.2f}, {ci.high:.2f}]; "
      f"{int((per_episode > 0).sum())} episodes with one)")
for lo, hi in zip(edges[:-1], edges[1:]):
    print(f"steps {lo}-{hi}: {per_step[lo - 5:hi - 5].sum():g}")
