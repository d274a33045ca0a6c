"""The pilot of ``docs/generalist/compare/imitate_tune_fast``: the ``generalist_2d_stage2`` recipe (its
mixture, reward and learning rate 1e-4) started from the policy fitted to the scripted teachers
(``docs/generalist/compare/imitation/from_g2d``: three rounds of ``python -m agents.imitation`` from
``generalist_2d_stage2``, then named ``generalist_2d``).
``python imitate_tune_fast.py SEED [STEPS]`` from a clone writes ``runs/imitate_tune_fast/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("imitate_tune_fast", "generalist_2d_stage2", sys.argv[1:],
          warm_start="ppo:docs/generalist/compare/imitation/from_g2d@last")
