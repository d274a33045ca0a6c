"""The pilot of ``docs/generalist/compare/tune_curve_3d``: the ``generalist_3d_stage1`` recipe (then shipped as ``generalist_3d``)
(3 M agent-steps, ``w_error`` 120, ``alive_bonus`` 1.0, learning rate 1e-4) started from
``pretrained:generalist_3d_stage1`` itself (then shipped as ``generalist_3d``), not its base, on the mixture ``generalist_3d_curve`` (six slots
of the curve, not two): a second stage, to tighten the curve of a model that already holds the
spheres. ``python tune_curve_3d.py SEED [STEPS]`` from a clone writes ``runs/tune_curve_3d/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("tune_curve_3d", "generalist_3d_stage1", sys.argv[1:], train_mix="generalist_3d_curve",
          warm_start="pretrained:generalist_3d_stage1")
