"""The pilot of ``docs/generalist/compare/tune_gyre_spaced``, whose seed 0 ships as ``generalist_2d``:
the second stage of ``tune_gyre_wide_half`` (the ``generalist_2d_stage1`` recipe, then shipped as
``generalist_2d``, started from ``pretrained:generalist_2d_stage1`` itself, the wide error term at
half the pull on the gyres) on ``generalist_2d_gyre_wide_spaced``,
with ``w_collision`` 90 on the gyres: that stage took ``gyre`` to 63.5% on one seed of two, at 45
collisions an episode. ``python tune_gyre_spaced.py SEED [STEPS]`` from a clone writes
``runs/tune_gyre_spaced/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("tune_gyre_spaced", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_wide_spaced",
          warm_start="pretrained:generalist_2d_stage1")
