"""The pilot of ``docs/generalist/compare/imitate_tune_slow``: the ``generalist_2d_stage2`` recipe (its
mixture and reward) started from the policy fitted to the scripted teachers (``docs/generalist/compare/imitation/from_g2d``: three rounds of
``python -m agents.imitation`` from ``generalist_2d_stage2``, then named ``generalist_2d``), at the learning
rate 3e-5: does reinforcement learning keep what imitation taught and tighten it? ``python
imitate_tune_slow.py SEED [STEPS]`` from a clone writes ``runs/imitate_tune_slow/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("imitate_tune_slow", "generalist_2d_stage2", sys.argv[1:],
          warm_start="ppo:docs/generalist/compare/imitation/from_g2d@last",
          hyperparams={**RECIPES["generalist_2d_stage2"]["hyperparams"], "learning_rate": 3e-5})
