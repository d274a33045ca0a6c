"""The pilot of ``docs/generalist/compare/warm_gyre_heavy``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``) (the
base trained on for 4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) on the mixture
``generalist_2d_gyre_heavy``: the two gyres drawn four times as often.
The shipped model sends 59% of its agents past the gyre's boundary in the first 60 steps, onto a
field whose gradient is 0, and they never come back; this asks whether more of the gyres teaches
it to stop at the boundary.
``python warm_gyre_heavy.py SEED [STEPS]`` from a clone writes ``runs/warm_gyre_heavy/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("warm_gyre_heavy", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_heavy")
