"""The pilot of ``docs/generalist/compare/hold_3d_reward``: the ``generalist_3d`` recipe with
``w_error`` 120 instead of 60, aimed at the hold oscillation of the shipped 3D model (its agents'
time spread about the sphere is 0.22% of the radius, the snake's 0.002%). With ``error_scale``
0.001, holding at 0.05% rather than 0.2% is worth ``w_error * 0.001 * log(3 / 1.5)``: 0.042 a
step at 60, 0.083 at 120. ``python hold_reward.py SEED`` from a clone writes
``runs/hold_3d_reward/seed_SEED``; seed 1 is the shipped model's seed.

``alive_bonus`` goes from 0.5 to 1.0 with it: at 100% error the error term costs 0.83 a step at
``w_error`` 120, above 0.5, and the first run (``w120_alive05_seed_1``, stopped at 4 M with a
validation log-error score of 0.75, against the shipped seed's 1.95) was paid to leave the domain."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
kwargs = {**recipe("generalist_3d_base"), "w_error": 120, "alive_bonus": 1.0}
train(**kwargs, seed=seed, out=f"runs/hold_3d_reward/seed_{seed}", threads=1, progress_bar=False)
