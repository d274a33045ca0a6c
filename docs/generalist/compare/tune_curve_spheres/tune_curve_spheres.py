"""The pilot of ``docs/generalist/compare/tune_curve_spheres``: ``tune_curve_slow`` (the shipped
``generalist_3d_stage1`` recipe started from ``pretrained:generalist_3d_stage1`` itself, then shipped as ``generalist_3d``, learning rate 3e-5) on
``generalist_3d_curve_spheres``, a third slot of 125 agents for the spheres beside the six of the
curve: every second stage on the curve mixture collided more on the spheres (0.5-2.5 times an
episode, against at most 0.2). ``python tune_curve_spheres.py SEED [STEPS]`` from a clone writes
``runs/tune_curve_spheres/seed_SEED``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import RECIPES

run_pilot("tune_curve_spheres", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve_spheres",
          warm_start="pretrained:generalist_3d_stage1",
          hyperparams={**RECIPES["generalist_3d_stage1"]["hyperparams"], "learning_rate": 3e-5})
