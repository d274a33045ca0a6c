"""The pilot of ``docs/generalist/compare/wide_error_tight``: the ``generalist_2d`` recipe with the
wide error term of ``compare/wide_error_term`` (``error_scale`` 0.01, ``w_error`` 30, collisions at
30 with the ramp at 10, ``alive_bonus`` 2), and one more world in the mixture: the paper's swarm
from the benchmark's tight start (``start_jitter`` 0.05 on the ring at the N = 25 spacing; the
mixture's other paper worlds start at the training jitter 0.2). ``python tight.py SEED`` from a
clone writes ``runs/wide_error_tight/seed_SEED``; the mixture is built here, not in the package."""

import dataclasses
import sys

from agents import world_mix
from agents.recipes import recipe
from agents.train import train

base = world_mix.GENERALIST_2D
tight = world_mix.Draw("swarm_tight", "paper_2d_swarm", {"start_jitter": 0.05}, (10, 25, 50, 100), 2.0)
mix = dataclasses.replace(base, name="generalist_2d_tight", draws=base.draws + (tight,))
world_mix.MIXTURES[mix.name] = mix
reward = {"error_scale": 0.01, "w_error": 30, "separation_distance": 0.1, "w_collision": 30,
          "separation_weight": 1 / 3, "alive_bonus": 2.0}
kwargs = {**recipe("generalist_2d_base"), **reward, "train_mix": mix.name}
seed = int(sys.argv[1])
train(**kwargs, seed=seed, out=f"runs/wide_error_tight/seed_{seed}", threads=1, progress_bar=False)
