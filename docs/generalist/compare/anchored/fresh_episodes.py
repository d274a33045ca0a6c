"""Runs' final models on validation episodes the pick did not choose them on.

``python fresh_episodes.py EVAL_SEED EPISODES RUN... [--record DIR]`` measures each run's ``last/`` policy (or the
package's, for ``pretrained:NAME``) as
``python -m agents.recipes --runs RUN --validation generalist_2d`` does (the 2D validation worlds,
the run's training overrides), but on ``EPISODES`` episodes a world from ``EVAL_SEED`` instead of
the run's ``eval_seed`` (1 000 000 for every 2D run, the episodes the pick chose on). It prints
one row per run, and with ``--record DIR`` writes each row to ``DIR/LABEL/pick_validation.json``
(``LABEL`` the run's folder name, or ``NAME`` for ``pretrained:NAME``) with its protocol and seed,
for ``compare/imitation/link_order/table.py``; a run's own ``pick_validation.json`` stays the pick's record.
The benchmark's seed (20261219) is far from any seed used here.
"""

import json
import sys
from pathlib import Path

from agents import pretrained
from agents.policies import load_policy
from agents.recipes import with_pick_scores
from agents.runs import run_config, set_threads
from agents.world_mix import evaluate_mixture, get_mixture
from swarm_env.world import World

argv = sys.argv[1:]
record = None
if "--record" in argv:
    at = argv.index("--record")
    record, argv = Path(argv[at + 1]), argv[:at] + argv[at + 2:]
if len(argv) < 3:
    raise SystemExit(f"usage: python fresh_episodes.py EVAL_SEED EPISODES RUN... [--record DIR] (got {len(argv)} arguments)")
eval_seed, episodes, runs = int(argv[0]), int(argv[1]), argv[2:]
set_threads(1)
print(f"eval_seed {eval_seed}, {episodes} episodes a world")
print("| run | pick score | log-error score | collision score | worlds with at most 1 collision (of 15) | over 1 collision |")
print("| --- | --- | --- | --- | --- | --- |")
for run in runs:
    name = run.removeprefix("pretrained:")
    folder, which = (pretrained.directory(name), "best") if name != run else (run, "last")  # a package model has no last/
    config = run_config(folder) | {"train_mix": "generalist_2d", "eval_episodes": episodes, "eval_seed": eval_seed}
    row = with_pick_scores(evaluate_mixture(lambda world, f=folder, w=which: load_policy(f, World(world, 1).layout, which=w), config))
    if record is not None:
        mix = get_mixture("generalist_2d")
        protocol = {"mixture": mix.name, "episodes": episodes, "eval_seed": eval_seed,
                    "worlds": [[label, scenario, dict(overrides)] for label, scenario, overrides in mix.validation]}
        (record / Path(name).name).mkdir(parents=True, exist_ok=True)
        (record / Path(name).name / "pick_validation.json").write_text(json.dumps({"protocol": protocol, "row": row}, indent=1))
    over = {k.removesuffix("/collisions_after_5"): v for k, v in row.items() if k.endswith("/collisions_after_5") and v > 1}
    print(f"| {run} | {row['pick_score']:.3f} | {row['log_error_score']:.3f} | {row['collision_score']:.3f} | "
          f"{row['safe_worlds']:.0f} | {', '.join(f'{k} {v:.1f}' for k, v in over.items()) or '-'} |", flush=True)
