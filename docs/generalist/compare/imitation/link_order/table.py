"""The validation table of runs, world by world: ``python table.py LABEL=RUN...`` prints one
column per run (its ``pick_validation.json``: mean error and collisions an episode from step 5),
one row per validation world, then the pick score and the worlds with at most one collision.
``LABEL=RUN,RUN,...`` makes one column of several runs (a recipe's seeds): each cell is then the
range over them, ``lowest-highest%, lowest-highest``."""

import json
import sys
from pathlib import Path

columns = [item.rpartition("=") for item in sys.argv[1:]]  # a label may hold "=", a path does not
rows = {label: [json.loads((Path(run) / "pick_validation.json").read_text())["row"] for run in runs.split(",")]
        for label, _, runs in columns}
first = columns[0][2].split(",")[0]
worlds = [w[0] for w in json.loads((Path(first) / "pick_validation.json").read_text())["protocol"]["worlds"]]


def cell(values, fmt):
    low, high = min(values), max(values)
    return fmt.format(low) if fmt.format(low) == fmt.format(high) else f"{fmt.format(low)}-{fmt.format(high)}"


print("| world | " + " | ".join(label for label, _, _ in columns) + " |")
print("| --- |" + " --- |" * len(columns))
for w in worlds:
    print(f"| `{w}` | " + " | ".join(f"{cell([100 * r[w + '/mean_error'] for r in rs], '{:.2f}')}%, "
                                     f"{cell([r[w + '/collisions_after_5'] for r in rs], '{:.1f}')}" for rs in rows.values()) + " |")
print("| pick score | " + " | ".join(cell([r["pick_score"] for r in rs], "{:.3f}") for rs in rows.values()) + " |")
print("| worlds with at most 1 collision (of 15) | " + " | ".join(cell([r["safe_worlds"] for r in rs], "{:.0f}") for rs in rows.values()) + " |")
