"""The pilot of ``docs/generalist/compare/warm_hold_2d``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``) (the
base trained on for 4 M agent-steps on ``generalist_2d_long100``, ``w_collision`` 30, learning rate
1e-4) with the 3D recipe's tighter hold, ``w_error`` 120 and ``alive_bonus`` 1.0: twice the pay
for holding the boundary, which from the 3D base held every 3D world tighter
(``compare/warm_hold_3d``). Six of the 15 2D tasks are 1.25-2.6 times the best law's error.
``python warm_hold_2d.py SEED [STEPS]`` from a clone writes ``runs/warm_hold_2d/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_hold_2d", "generalist_2d_stage1", sys.argv[1:], w_error=120, alive_bonus=1.0)
