"""The pilot of ``docs/generalist/compare/warm_gyre_room``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``) (the
base trained on for 4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) on the mixture
``generalist_2d_gyre_room``: the separation ramp starts at 0.06 instead of 0.1 on the two gyres
only, where the boundary is 0.063-0.070 per agent and the ramp from 0.1 paid more for leaving it
than for tracking it. From scratch a ramp from 0.06 on every world halved the gyres' error and
collided everywhere (``compare/separation_0.06``); here the other worlds keep the ramp from 0.1.
``python warm_gyre_room.py SEED [STEPS]`` from a clone writes ``runs/warm_gyre_room/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_gyre_room", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_room")
