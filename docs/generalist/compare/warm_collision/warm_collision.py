"""The pilot of ``docs/generalist/compare/warm_collision``: the run of ``compare/warm_long100`` (the
old shipped ``generalist_2d`` (now ``generalist_2d_base``) trained on for 4 M agent-steps on ``generalist_2d_long100``, learning rate
1e-4) with the separation ramp's weight ``w_collision`` at 30 instead of 10. From scratch a
stronger separation costs the approach; a warm start already knows it.
``python warm_collision.py SEED [STEPS]`` from a clone writes ``runs/warm_collision/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("warm_collision", "generalist_2d_base", sys.argv[1:],
          train_mix="generalist_2d_long100", total_steps=4_000_000, eval_every=2_000_000,
          checkpoint_every=2_000_000, warm_start="pretrained:generalist_2d_base", w_collision=30,
          hyperparams={**RECIPES["generalist_2d_base"]["hyperparams"], "learning_rate": 1e-4})
