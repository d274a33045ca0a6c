"""The pilot of ``docs/generalist/compare/warm_gyre_wide_room``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``)
(the base trained on for 4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) on the mixture
``generalist_2d_gyre_wide_room``: on the two gyres only, the wide error term at half the pull
(``error_scale`` 0.1, ``w_error`` 5, ``alive_bonus`` 1.5) and the separation ramp from 0.06, for
the seeds whose wide term held the gyre tighter crowded its short boundary.
``python warm_gyre_wide_room.py SEED [STEPS]`` from a clone writes ``runs/warm_gyre_wide_room/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_gyre_wide_room", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_wide_room")
