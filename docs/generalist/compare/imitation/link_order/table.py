"""The validation table of runs, world by world: ``python table.py LABEL=RUN...`` prints one
column per run (its ``pick_validation.json``: mean error and collisions an episode from step 5),
one row per validation world, then the pick score and the worlds with at most one collision."""

import json
import sys
from pathlib import Path

runs = [item.rpartition("=") for item in sys.argv[1:]]  # a label may hold "=", a path does not
rows = {label: json.loads((Path(run) / "pick_validation.json").read_text())["row"] for label, _, run in runs}
worlds = [w[0] for w in json.loads((Path(runs[0][2]) / "pick_validation.json").read_text())["protocol"]["worlds"]]
print("| world | " + " | ".join(label for label, _, _ in runs) + " |")
print("| --- |" + " --- |" * len(runs))
for w in worlds:
    print(f"| `{w}` | " + " | ".join(f"{r[w + '/mean_error']:.2%}, {r[w + '/collisions_after_5']:.1f}" for r in rows.values()) + " |")
print("| pick score | " + " | ".join(f"{r['pick_score']:.3f}" for r in rows.values()) + " |")
print("| worlds with at most 1 collision (of 15) | " + " | ".join(f"{r['safe_worlds']:.0f}" for r in rows.values()) + " |")
