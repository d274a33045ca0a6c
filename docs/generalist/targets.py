"""The 2D targets of the generalist issue, read from a benchmark's ``results.json``.

``python docs/generalist/targets.py [RESULTS] [SPEC ...]`` (defaults ``docs/benchmark/results.json``
and ``pretrained:generalist_2d``) prints, for each spec, over the tasks of the ``swarm``,
``faults`` and ``beyond`` suites it ran on:

| line | what it reads |
| --- | --- |
| IQM | the suite's IQM of the normalised score, with its 95% interval |
| P(better than the snake) | the suite's probability of improvement over the snake |
| within 25% | the tasks whose mean error is at most 1.25 times the task's best scripted law's, and the ratio of the others |
| safe | the tasks with at most 1 collision an episode from step 5 (``collisions_after_5``), and the count with its interval on the others |

Nothing is run: every figure is the benchmark's own (``swarm-env benchmark``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from agents.recipes import SAFE_COLLISIONS

SUITES = ("swarm", "faults", "beyond")
#: the issue's bound on accuracy: mean error at most 25% above the best law's (its bound on safety,
#: at most 1 collision an episode from step 5, is the pick's: agents.recipes.SAFE_COLLISIONS)
RATIO = 1.25


def targets(results: dict, spec: str) -> list[str]:
    """The lines of the module table for ``spec`` in ``results``."""
    lines = []
    for suite in SUITES:
        agg = results["aggregate_by_suite"].get(suite, {}).get(spec)
        if agg:
            iqm, p = agg["iqm"], agg["prob_improvement_over_snake"]
            lines.append(f"{suite}: IQM {iqm['estimate']:.2f} [{iqm['low']:.2f}, {iqm['high']:.2f}], "
                         f"P(better than the snake) {p['estimate']:.2f} [{p['low']:.2f}, {p['high']:.2f}]")
    ratios, collisions = {}, {}
    for name, task in results["tasks"].items():
        row = task["results"].get(spec)
        if task["suite"] not in SUITES or not row or row["status"] != "ok":
            continue
        best = task["results"][task["best_law"]]["metrics"]["mean_error"]["estimate"]
        ratios[name] = row["metrics"]["mean_error"]["estimate"] / best
        collisions[name] = row["metrics"]["collisions_after_5"]
    within = sorted((n for n in ratios if ratios[n] <= RATIO), key=ratios.get)
    over = sorted((n for n in ratios if ratios[n] > RATIO), key=ratios.get)
    lines.append(f"within 25% of the best law on {len(within)} of {len(ratios)}: "
                 + ", ".join(f"{n} {ratios[n]:.2f}" for n in within)
                 + "; over: " + (", ".join(f"{n} {ratios[n]:.2f}" for n in over) or "none"))
    unsafe = [n for n in collisions if collisions[n]["estimate"] > SAFE_COLLISIONS]
    total = sum(c["estimate"] for c in collisions.values())
    lines.append(f"at most 1 collision an episode from step 5 on {len(collisions) - len(unsafe)} of {len(collisions)} "
                 f"({total:.2f} summed); over: "
                 + (", ".join(f"{n} {collisions[n]['estimate']:.2f} [{collisions[n]['low']:.2f}, {collisions[n]['high']:.2f}]"
                              for n in unsafe) or "none"))
    return lines


def main(argv: list[str]) -> int:
    path = Path(argv[0]) if argv else Path("docs/benchmark/results.json")
    results = json.loads(path.read_text())
    for spec in argv[1:] or ["pretrained:generalist_2d"]:
        print(f"## {spec}")
        print("\n".join(f"- {line}" for line in targets(results, spec)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
