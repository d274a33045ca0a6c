"""The pilot of ``docs/generalist/compare/tune_curve_slow``: the second stage of ``tune_curve_3d``
(the ``generalist_3d_stage1`` recipe (then shipped as ``generalist_3d``) started from ``pretrained:generalist_3d`` itself, on
``generalist_3d_curve``, six slots of the curve) at a learning rate of 3e-5, not 1e-4, decaying to
0: that stage held the curve tighter (0.51-0.60% on validation, against 0.91%) but collided 1.0-1.8
times an episode on one or two spheres, and three times the collision weight did not help; a slower
stage may keep more of the shipped model's separation. ``python tune_curve_slow.py SEED [STEPS]``
from a clone writes ``runs/tune_curve_slow/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("tune_curve_slow", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve",
          warm_start="pretrained:generalist_3d_stage1",
          hyperparams={**RECIPES["generalist_3d_stage1"]["hyperparams"], "learning_rate": 3e-5})
