"""The mean of several runs' final policies, measured as one policy on the 2D generalist's validation
worlds: each agent's command is the mean of the members' world-frame velocities for its observation.
The episodes are the first run's (its evaluation seed, 8 episodes a world, as the pick's
:func:`agents.recipes.validate`), so the row compares with that run's ``pick_validation.json``.

``python ensemble.py OUT.json RUN [RUN ...]`` (each RUN a directory with ``last/``) writes the row to
OUT.json and prints its scores; ``six_on1.json`` is the six seeds of the shipped recipe, on seed 1's
episodes (README.md)."""
import json
import sys

import numpy as np
import torch

from agents.policies import load_policy
from agents.recipes import with_pick_scores
from agents.runs import run_config
from agents.world_mix import evaluate_mixture
from baselines.policies import BatchPolicy
from swarm_env.world import World


class Mean(BatchPolicy):
    def __init__(self, members):
        self.members = members

    def reset(self):
        for m in self.members:
            m.reset()

    def act_batch(self, obs):
        return np.mean([m.act_batch(obs) for m in self.members], axis=0)


torch.set_num_threads(1)
out, runs = sys.argv[1], sys.argv[2:]
config = run_config(runs[0])


def policy_for(world_config):
    layout = World(world_config, 1).layout
    return Mean([load_policy(r, layout, which="last") for r in runs])


row = with_pick_scores(evaluate_mixture(policy_for, {**config, "train_mix": "generalist_2d", "eval_episodes": 8}))
with open(out, "w") as f:
    json.dump({"runs": runs, "row": row}, f, indent=1)
print(json.dumps({k: round(v, 4) for k, v in row.items() if "/" in k or "score" in k}, indent=0))
