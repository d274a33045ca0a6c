"""The pilot of ``docs/generalist/compare/anchored``: reinforcement learning that keeps what
imitation taught. The ``generalist_2d_stage2`` recipe (its mixture, reward and learning rate 1e-4,
4 M agent-steps), started from ``generalist_2d_imitation`` (the imitation recipe's seed 1, shipped as ``generalist_2d`` when the pilot ran) and
anchored to it (:mod:`agents.anchored`): PPO's loss plus ``W`` times the squared distance of the
mean action from the start's (default 100), after a critic warm-up of ``U`` agent-steps (default
500 000). ``--collision C`` pays ``w_collision = C`` instead of the recipe's 30 on every
world but the two gyres, whose draws keep their own 90; ``--mix NAME`` trains on mixture ``NAME``
instead of the recipe's; ``--by-world PATTERN=W2[,PATTERN=W2...]`` anchors the worlds whose label
matches ``PATTERN`` (``"*/lag"``, ``"random_gyre/*"``) with ``W2`` instead of ``W``
(``anchor_by_world``). ``python anchored.py SEED [STEPS [OUT]] [--anchor W] [--warmup U] [--collision C]
[--mix NAME] [--by-world ...]`` from a clone writes ``OUT`` (default
``runs/anchored/w{W}_u{U}[_c{C}][_NAME][_bw]_seed_{SEED}``)."""

import sys

from agents.pilots import run_pilot
from agents.recipes import recipe

args, options = [], {"--anchor": "100", "--warmup": "500000", "--collision": None, "--mix": None, "--by-world": None}
argv = iter(sys.argv[1:])
for arg in argv:
    if arg in options:
        options[arg] = next(argv, None)
        if options[arg] is None or options[arg].startswith("--"):
            raise SystemExit(f"usage: {arg} takes a value")
    else:
        args.append(arg)
anchor, warmup, collision = options["--anchor"], options["--warmup"], options["--collision"]
mix, by_world = options["--mix"], options["--by-world"]
changes = ({} if collision is None else {"w_collision": float(collision)}) | ({} if mix is None else {"train_mix": mix})
hyperparams = recipe("generalist_2d_stage2")["hyperparams"] | {"link_order": True, "anchor_weight": float(anchor), "critic_warmup": int(warmup)}
if by_world is not None:
    pairs = [item.rpartition("=") for item in by_world.split(",")]
    if any(not p or not w for p, _, w in pairs):
        raise SystemExit(f"usage: --by-world PATTERN=W[,PATTERN=W...], got {by_world!r}")
    hyperparams["anchor_by_world"] = {p: float(w) for p, _, w in pairs}
if len(args) == 1:
    args.append(str(recipe("generalist_2d_stage2")["total_steps"]))
if len(args) == 2:
    args.append(f"runs/anchored/w{anchor}_u{warmup}{'' if collision is None else f'_c{collision}'}{'' if mix is None else f'_{mix}'}{'' if by_world is None else '_bw'}_seed_{args[0]}")
run_pilot("anchored", "generalist_2d_stage2", args, warm_start="pretrained:generalist_2d_imitation", hyperparams=hyperparams, **changes)
