"""The pilot of ``docs/generalist/compare/anchored``: reinforcement learning that keeps what
imitation taught. The ``generalist_2d_stage2`` recipe (its mixture, reward and learning rate 1e-4),
started from the shipped ``generalist_2d`` (the imitation recipe's seed 1) and anchored to it
(:mod:`agents.anchored`): PPO's loss plus ``ANCHOR`` times the squared distance of the mean action
from the start's, after a critic warm-up of ``WARMUP`` agent-steps.
``python anchored.py ANCHOR WARMUP SEED [STEPS]`` from a clone writes
``runs/anchored/w{ANCHOR}_u{WARMUP}_seed_{SEED}``."""

import sys

from agents.pilots import run_pilot
from agents.recipes import recipe

if not 4 <= len(sys.argv) <= 5:
    raise SystemExit(f"usage: python anchored.py ANCHOR WARMUP SEED [STEPS] (got {len(sys.argv) - 1} arguments)")
anchor, warmup, seed = sys.argv[1:4]
base = recipe("generalist_2d_stage2")
steps = sys.argv[4] if len(sys.argv) > 4 else str(base["total_steps"])
hyperparams = base["hyperparams"] | {"link_order": True, "anchor_weight": float(anchor), "critic_warmup": int(warmup)}
run_pilot("anchored", "generalist_2d_stage2", [seed, steps, f"runs/anchored/w{anchor}_u{warmup}_seed_{seed}"],
          warm_start="pretrained:generalist_2d", hyperparams=hyperparams)
