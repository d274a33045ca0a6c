"""The pilot of ``docs/generalist/compare/warm_collision``: the run of ``compare/warm_long100`` (the
old shipped ``generalist_2d`` (now ``generalist_2d_base``) trained on for 4 M agent-steps on ``generalist_2d_long100``, learning rate
1e-4) with the separation ramp's weight ``w_collision`` at 30 instead of 10. From scratch a
stronger separation costs the approach; a warm start already knows it.
``python warm_collision.py SEED [STEPS]`` from a clone writes ``runs/warm_collision/seed_SEED``."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 4_000_000
kwargs = recipe("generalist_2d_base")
kwargs |= {"train_mix": "generalist_2d_long100", "total_steps": steps, "eval_every": 2_000_000,
           "checkpoint_every": 2_000_000, "warm_start": "pretrained:generalist_2d_base", "w_collision": 30,
           "hyperparams": {**kwargs["hyperparams"], "learning_rate": 1e-4}}
out = sys.argv[3] if len(sys.argv) > 3 else f"runs/warm_collision/seed_{seed}"
train(**kwargs, seed=seed, out=out, threads=1, progress_bar=False)
