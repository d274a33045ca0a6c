"""Runs' final models on validation episodes the pick did not choose them on.

``python fresh_episodes.py EVAL_SEED EPISODES RUN... [--record DIR]`` measures each run's ``last/``
policy (or the package's, for ``pretrained:NAME``) as
``python -m agents.recipes --runs RUN --validation generalist_2d`` does (the 2D validation worlds,
the run's training overrides), but on ``EPISODES`` episodes a world from ``EVAL_SEED`` instead of
the run's ``eval_seed`` (1 000 000 for the imitation runs, the episodes the pick chose on):
:func:`agents.recipes.measure`. It prints the table of ``agents.recipes``, and with
``--record DIR`` writes each row to ``DIR/LABEL/pick_validation.json`` (``LABEL`` the run's folder
name, or ``NAME`` for ``pretrained:NAME``) with its protocol and seed, for
``compare/imitation/link_order/table.py``; a run's own ``pick_validation.json`` stays the pick's
record. The benchmark's seed (20261219) is far from any seed used here.
"""

import json
import sys
from pathlib import Path

from agents import pretrained
from agents.recipes import measure, validation_table
from agents.runs import set_threads

argv = sys.argv[1:]
record = None
if "--record" in argv:
    at = argv.index("--record")
    record, argv = Path(argv[at + 1]), argv[:at] + argv[at + 2:]
if len(argv) < 3:
    raise SystemExit(f"usage: python fresh_episodes.py EVAL_SEED EPISODES RUN... [--record DIR] (got {len(argv)} arguments)")
eval_seed, episodes, runs = int(argv[0]), int(argv[1]), argv[2:]
set_threads(1)
rows = {}
for run in runs:
    name = run.removeprefix("pretrained:")
    folder, which = (pretrained.directory(name), "best") if name != run else (run, "last")  # a package model has no last/
    protocol, rows[run] = measure(folder, episodes, "generalist_2d", eval_seed, which)
    if record is not None:
        (record / Path(name).name).mkdir(parents=True, exist_ok=True)
        (record / Path(name).name / "pick_validation.json").write_text(json.dumps({"protocol": protocol, "row": rows[run]}, indent=1))
print(f"eval_seed {eval_seed}, {episodes} episodes a world")
print(validation_table(rows))
