"""The teacher that ``python -m agents.imitation --approach K`` fits, measured as a policy: policy
A for the first K steps of each episode, policy B after (:class:`agents.imitation.Handover`, the
teacher's own class). Each validation world of the 2D generalist
(8 episodes, the runs' validation seeds, never the benchmark's) gives the swarm mean error and the
collisions an episode from step 5, for each K (0: B alone).

``python ceiling.py swarm_n10,swarm_n25 pretrained:generalist_2d_stage2+shield snake+shield 0,15,25``
from a clone prints rows of ``ceiling.md``."""

import sys

from agents import pretrained
from agents.backends import make_any_policy
from agents.imitation import Handover
from agents.metrics import rollout, summarise
from agents.runs import RunConfig, run_config
from agents.world_mix import validation_world
from swarm_env.world import World

run = RunConfig.of({**run_config(pretrained.directory("generalist_2d_imitation")), "eval_episodes": 8})
first, then, ks = sys.argv[2], sys.argv[3], [int(k) for k in sys.argv[4].split(",")]
print("| world | " + " | ".join(f"K = {k}" for k in ks) + " |")
print("| --- " * (len(ks) + 1) + "|")
for label in sys.argv[1].split(","):
    world_config = validation_world(run, label)
    cells = []
    for k in ks:
        world = World(world_config, run.eval_episodes)
        policy = make_any_policy(then, world) if k == 0 else Handover(make_any_policy(first, world), make_any_policy(then, world), world, k)
        s = summarise(rollout(world_config, policy, run.eval_episodes, run.eval_seed, world=world))
        cells.append(f"{100 * s['mean_error']:.3f}%, {s['collisions_after_5']:.2f}")
    print(f"| `{label}` | " + " | ".join(cells) + " |", flush=True)
