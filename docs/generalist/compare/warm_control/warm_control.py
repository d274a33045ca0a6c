"""The control of the 2D warm starts (``compare/warm_long100``, ``compare/warm_collision``): the
shipped ``generalist_2d`` trained on for 4 M agent-steps more on its own recipe's mixture and reward,
learning rate 1e-4 (:mod:`agents.warm_start`). What changes against it is the lever; what changes
against the shipped model is more training alone. ``python warm_control.py SEED [STEPS]`` from a
clone writes ``runs/warm_control/seed_SEED``."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 4_000_000
kwargs = recipe("generalist_2d_base")
kwargs |= {"total_steps": steps, "eval_every": 2_000_000, "checkpoint_every": 2_000_000,
           "warm_start": "pretrained:generalist_2d_base", "hyperparams": {**kwargs["hyperparams"], "learning_rate": 1e-4}}
out = sys.argv[3] if len(sys.argv) > 3 else f"runs/warm_control/seed_{seed}"
train(**kwargs, seed=seed, out=out, threads=1, progress_bar=False)
