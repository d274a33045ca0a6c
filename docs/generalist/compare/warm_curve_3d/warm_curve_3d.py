"""The pilot of ``docs/generalist/compare/warm_curve_3d``: the ``generalist_3d_stage1`` recipe (then shipped as ``generalist_3d``) (the
base trained on for 3 M agent-steps, ``w_error`` 120, ``alive_bonus`` 1.0, learning rate 1e-4) on
the mixture ``generalist_3d_curve``, with six slots of the curve instead of two (84 of 334 agents
on it instead of 28 of 278): the curve is the 3D world the shipped model is furthest from the best
law on (0.95% against the gradient law's 0.07%).
``python warm_curve_3d.py SEED [STEPS]`` from a clone writes ``runs/warm_curve_3d/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_curve_3d", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve")
