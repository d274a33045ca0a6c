"""The pilot of ``docs/generalist/compare/warm_lag``: ``generalist_2d_stage1`` (then shipped as
``generalist_2d``; itself ``generalist_2d_base`` trained on) trained on for 4 M agent-steps more with its own recipe, on
``generalist_2d_long100`` with the lag fault drawn three times as often (3 of 8 episodes, against 1
of 6): under lag it collides 10.5 times an episode from step 5 on the benchmark.
``python warm_lag.py SEED [STEPS]`` from a clone writes ``runs/warm_lag/seed_SEED``; the mixture is
built here, not in the package."""

import dataclasses
import sys

from agents import world_mix
from agents.pilots import run_pilot

base = world_mix.GENERALIST_2D_LONG100
mix = dataclasses.replace(base, name="generalist_2d_long100_lag3", faults=base.faults + ("lag", "lag"))
world_mix.MIXTURES[mix.name] = mix
run_pilot("warm_lag", "generalist_2d_stage1", sys.argv[1:], train_mix=mix.name, total_steps=4_000_000,
          warm_start="pretrained:generalist_2d_stage1")
