"""The pilot of ``docs/generalist/compare/long_episodes_n100``: the ``generalist_2d`` recipe at 8 M
agent-steps, with the N = 100 slot's paper worlds on 1000-step episodes (the evaluation's length;
the recipe's paper worlds run 300). ``python long100.py SEED`` from a clone writes
``runs/long100_8m_sSEED``; the mixture is built here, not in the package."""

import dataclasses
import sys

from agents import world_mix
from agents.recipes import recipe
from agents.train import train

base = world_mix.GENERALIST_2D
draws = []
for d in base.draws:
    if d.sizes is not None and 100 in d.sizes:
        draws.append(dataclasses.replace(d, sizes=tuple(s for s in d.sizes if s != 100)))
        draws.append(dataclasses.replace(d, label=d.label + "_long", sizes=(100,),
                                         overrides={**d.overrides, "max_cycles": 1000}))
    else:
        draws.append(d)
mix = dataclasses.replace(base, name="generalist_2d_long100", draws=tuple(draws))
world_mix.MIXTURES[mix.name] = mix
kwargs = {**recipe("generalist_2d_base"), "train_mix": mix.name, "total_steps": 8_000_000}
seed = int(sys.argv[1])
train(**kwargs, seed=seed, out=f"runs/long100_8m_s{seed}", progress_bar=False)
