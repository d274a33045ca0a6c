"""The pilot of ``docs/generalist/compare/warm_long100``: the old shipped ``generalist_2d`` (now ``generalist_2d_base``) trained on
for 4 M agent-steps more, on the mixture ``generalist_2d_long100`` (its N = 100 slot's paper worlds
on 1000-step episodes), with the recipe's reward and a learning rate of 1e-4 decaying to 0
(:mod:`agents.warm_start`). ``python warm_long100.py SEED [STEPS]`` from a clone writes
``runs/warm_long100/seed_SEED``; the seed draws the worlds and the action noise."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("warm_long100", "generalist_2d_base", sys.argv[1:],
          train_mix="generalist_2d_long100", total_steps=4_000_000, eval_every=2_000_000,
          checkpoint_every=2_000_000, warm_start="pretrained:generalist_2d_base", hyperparams={**RECIPES["generalist_2d_base"]["hyperparams"], "learning_rate": 1e-4})
