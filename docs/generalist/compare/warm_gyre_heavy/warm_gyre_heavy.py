"""The pilot of ``docs/generalist/compare/warm_gyre_heavy``: the shipped ``generalist_2d`` recipe (the
base trained on for 4 M agent-steps, ``w_collision`` 30, learning rate 1e-4) on the mixture
``generalist_2d_gyre_heavy``: the two gyres drawn four times as often.
The shipped model sends 59% of its agents past the gyre's boundary in the first 60 steps, onto a
field whose gradient is 0, and they never come back; this asks whether more of the gyres teaches
it to stop at the boundary.
``python warm_gyre_heavy.py SEED [STEPS]`` from a clone writes ``runs/warm_gyre_heavy/seed_SEED``."""

import sys

from agents.recipes import recipe
from agents.train import train

seed = int(sys.argv[1])
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 4_000_000
kwargs = recipe("generalist_2d") | {"train_mix": "generalist_2d_gyre_heavy", "total_steps": steps}
out = sys.argv[3] if len(sys.argv) > 3 else f"runs/warm_gyre_heavy/seed_{seed}"
train(**kwargs, seed=seed, out=out, threads=1, progress_bar=False)
