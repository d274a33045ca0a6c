"""The pilot of ``docs/generalist/compare/closing_penalty``: the ``generalist_2d`` recipe, 16 M
agent-steps, with the training-only closing-speed term of :mod:`agents.closing` (weight W,
horizon 3 steps). ``python closing.py SEED W`` from a clone writes
``runs/closing_penalty/wW_seed_SEED``. Seed 1 is the shipped model's seed: the same initial
weights and world draws. The first run, ``w3_seed_1``, was stopped at 6 M: a term of up to 3 a
step, above the alive bonus of 0.5, made leaving the domain pay."""

import sys

from agents.recipes import recipe
from agents.train import train

seed, weight = int(sys.argv[1]), float(sys.argv[2])
kwargs = {**recipe("generalist_2d_base"), "closing_penalty": {"weight": weight, "horizon": 3}}
train(**kwargs, seed=seed, out=f"runs/closing_penalty/w{weight:g}_seed_{seed}", threads=1, progress_bar=False)
