"""The pilot of ``docs/generalist/compare/closing_penalty``: the ``generalist_2d`` recipe, 16 M
agent-steps, with the training-only closing-speed term of :mod:`agents.closing` (weight 3,
horizon 3 steps). ``python closing.py SEED`` from a clone writes ``runs/closing_penalty/seed_SEED``.
Seed 1 is the shipped model's seed: the same initial weights and the same world draws."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
kwargs = {**recipe("generalist_2d"), "closing_penalty": {"weight": 3.0, "horizon": 3}}
train(**kwargs, seed=seed, out=f"runs/closing_penalty/seed_{seed}", threads=1, progress_bar=False)
