"""The pilot of ``docs/generalist/compare/long_n100_16m``: the ``generalist_2d`` recipe, 16 M
agent-steps, trained on the mixture ``generalist_2d_long100`` (:data:`agents.world_mix.GENERALIST_2D_LONG100`:
the N = 100 slot's paper worlds on 1000-step episodes). ``python long100_16m.py SEED`` from a
clone writes ``runs/long100_16m/seed_SEED``. The 8 M pilot of ``compare/long_episodes_n100`` built
the same mixture in its script."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
kwargs = {**recipe("generalist_2d_base"), "train_mix": "generalist_2d_long100"}
train(**kwargs, seed=seed, out=f"runs/long100_16m/seed_{seed}", threads=1, progress_bar=False)
