"""The control of the 2D warm starts (``compare/warm_long100``, ``compare/warm_collision``): the
shipped ``generalist_2d`` trained on for 4 M agent-steps more on its own recipe's mixture and reward,
learning rate 1e-4 (:mod:`agents.warm_start`). What changes against it is the lever; what changes
against the shipped model is more training alone. ``python warm_control.py SEED [STEPS]`` from a
clone writes ``runs/warm_control/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("warm_control", "generalist_2d_base", sys.argv[1:],
          total_steps=4_000_000, eval_every=2_000_000, checkpoint_every=2_000_000,
          warm_start="pretrained:generalist_2d_base", hyperparams={**RECIPES["generalist_2d_base"]["hyperparams"], "learning_rate": 1e-4})
