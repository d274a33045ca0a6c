"""The pilots of ``docs/generalist/compare/hold_3d``: the ``generalist_3d`` recipe with one change
to the action, aimed at the hold oscillation of the shipped 3D model (its agents' time spread
about the sphere is 0.22% of the radius, the snake's 0.002%). ``python hold_3d.py KIND SEED``
from a clone writes ``runs/hold_3d/KIND_seed_SEED``: ``scale6`` halves ``action_scale`` (12 to 6,
so the largest step halves), ``power15`` sets ``action_power`` 1.5 (2 took the 2D relay away but
lost the 3D curve, ``compare/action_power_3d``)."""

import sys

from agents.recipes import recipe
from agents.train import train

CHANGES = {"scale6": {"action_scale": 6.0}, "power15": {"action_power": 1.5}}
kind, seed = sys.argv[1], int(sys.argv[2])
kwargs = recipe("generalist_3d_base")
kwargs["env_kwargs"] = {**kwargs["env_kwargs"], **CHANGES[kind]}
train(**kwargs, seed=seed, out=f"runs/hold_3d/{kind}_seed_{seed}", threads=1, progress_bar=False)
