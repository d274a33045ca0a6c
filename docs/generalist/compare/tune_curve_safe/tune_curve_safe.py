"""The pilot of ``docs/generalist/compare/tune_curve_safe``: the second stage of ``tune_curve_3d``
(the ``generalist_3d_stage1`` recipe (then shipped as ``generalist_3d``) started from ``pretrained:generalist_3d`` itself, on
``generalist_3d_curve``, six slots of the curve) with ``w_collision`` 30, not 10, as the 2D recipe
took it: that stage held the curve tighter (0.51-0.60% on validation, against 0.91%) and the
spheres as tight, but collided 1.0-1.8 times an episode on one or two spheres.
``python tune_curve_safe.py SEED [STEPS]`` from a clone writes ``runs/tune_curve_safe/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("tune_curve_safe", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve",
          warm_start="pretrained:generalist_3d_stage1", w_collision=30)
