"""The pilot of ``docs/generalist/compare/tune_gyre_wide_half``: the ``generalist_2d_stage1`` recipe (then the shipped ``generalist_2d``)
(4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) started from ``pretrained:generalist_2d_stage1``
itself, not its base, on the mixture ``generalist_2d_gyre_wide_half`` (the wide error term at half
the pull on the two gyres only): a second stage, to teach the way back on the gyres to a model
that already holds the other worlds. ``python tune_gyre_wide_half.py SEED [STEPS]`` from a clone
writes ``runs/tune_gyre_wide_half/seed_SEED``."""

import sys

from agents.pilots import run_pilot

run_pilot("tune_gyre_wide_half", "generalist_2d_stage1", sys.argv[1:], train_mix="generalist_2d_gyre_wide_half",
          warm_start="pretrained:generalist_2d_stage1")
