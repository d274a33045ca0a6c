"""The pilot of ``docs/generalist/compare/warm_curve_paid``: the ``generalist_3d_stage1`` recipe (then shipped as ``generalist_3d``) (the
base trained on for 3 M agent-steps, ``w_error`` 120, ``alive_bonus`` 1.0, learning rate 1e-4) on
the mixture ``generalist_3d_curve_paid``: six slots of the curve, each paid twice the recipe's
reward for the hold there (``w_error`` 240, ``alive_bonus`` 2.0). On six slots alone, one seed of
two held the curve at 0.63% against the shipped model's 0.92% on validation (``compare/warm_curve_3d``).
``python warm_curve_paid.py SEED [STEPS]`` from a clone writes ``runs/warm_curve_paid/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_curve_paid", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve_paid")
