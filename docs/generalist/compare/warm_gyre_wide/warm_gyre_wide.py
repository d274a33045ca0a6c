"""The pilot of ``docs/generalist/compare/warm_gyre_wide``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``) (the
base trained on for 4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) on the mixture
``generalist_2d_gyre_wide``: on the two gyres only, a wide error term (``error_scale`` 0.1,
``w_error`` 10, ``alive_bonus`` 3.0) that keeps paying for the way back off the blob, where the
recipe's log term is nearly flat and the shipped model's agents, past the boundary, never return.
``python warm_gyre_wide.py SEED [STEPS]`` from a clone writes ``runs/warm_gyre_wide/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_gyre_wide", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_wide")
