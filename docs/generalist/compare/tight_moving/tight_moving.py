"""The pilot of ``docs/generalist/compare/tight_moving``: the pilot of ``compare/wide_error_tight``
(the ``generalist_2d`` recipe with the wide error term: ``error_scale`` 0.01, ``w_error`` 30,
collisions at 30 with the ramp at 10, ``alive_bonus`` 2; and the paper's swarm from the
benchmark's tight start, ``start_jitter`` 0.05, weight 2), with the two moving fields from the
tight start as well (weight 1 each, every size). The benchmark starts all of its paper-field tasks
at 0.05, and that pilot collided 2.8-3.6 times an episode on the moving fields in steps 5-15.
``python tight_moving.py SEED`` from a clone writes ``runs/tight_moving/seed_SEED``; the mixture
is built here, not in the package."""

import dataclasses
import sys

from agents import world_mix
from agents.recipes import recipe
from agents.train import train

SIZES = (10, 25, 50, 100)
base = world_mix.GENERALIST_2D
tight = (
    world_mix.Draw("swarm_tight", "paper_2d_swarm", {"start_jitter": 0.05}, SIZES, 2.0),
    world_mix.Draw("moving_a010_tight", "paper_2d_time_varying", {"A0": 0.1, "start_jitter": 0.05}, SIZES, 1.0),
    world_mix.Draw("moving_a015_tight", "paper_2d_time_varying", {"A0": 0.15, "start_jitter": 0.05}, SIZES, 1.0),
)
mix = dataclasses.replace(base, name="generalist_2d_tight_moving", draws=base.draws + tight)
world_mix.MIXTURES[mix.name] = mix
reward = {"error_scale": 0.01, "w_error": 30, "separation_distance": 0.1, "w_collision": 30,
          "separation_weight": 1 / 3, "alive_bonus": 2.0}
kwargs = {**recipe("generalist_2d_base"), **reward, "train_mix": mix.name}
seed = int(sys.argv[1])
train(**kwargs, seed=seed, out=f"runs/tight_moving/seed_{seed}", threads=1, progress_bar=False)
