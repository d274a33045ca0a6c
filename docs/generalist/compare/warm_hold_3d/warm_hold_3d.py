"""The pilot of ``docs/generalist/compare/warm_hold_3d``: the old shipped ``generalist_3d`` (now ``generalist_3d_base``) trained on
for 3 M agent-steps more with the reward of ``compare/hold_3d_reward`` (``w_error`` 120,
``alive_bonus`` 1.0: twice the pay for a tight hold) and a learning rate of 1e-4 decaying to 0
(:mod:`agents.warm_start`). From scratch that reward held the spheres tighter and lost the curve;
this asks whether the shipped model can learn the tighter hold and keep the curve.
``python warm_hold_3d.py SEED [STEPS]`` from a clone writes ``runs/warm_hold_3d/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("warm_hold_3d", "generalist_3d_base", sys.argv[1:],
          w_error=120, alive_bonus=1.0, total_steps=3_000_000, eval_every=1_000_000,
          checkpoint_every=3_000_000, warm_start="pretrained:generalist_3d_base", hyperparams={**RECIPES["generalist_3d_base"]["hyperparams"], "learning_rate": 1e-4})
