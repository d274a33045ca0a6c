"""``docs/generalist/targets.py``: the issue's 2D targets read from a benchmark's results."""

from __future__ import annotations

import importlib.util
from pathlib import Path

_SCRIPT = Path(__file__).resolve().parents[1] / "docs" / "generalist" / "targets.py"


def _targets():
    spec = importlib.util.spec_from_file_location("targets", _SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.targets


def _row(error: float, collisions: float, status: str = "ok") -> dict:
    return {"status": status, "metrics": {"mean_error": {"estimate": error},
                                          "collisions_after_5": {"estimate": collisions, "low": 0.0, "high": 2 * collisions}}}


def test_targets_read_the_ratio_to_each_task_s_best_law_and_the_collisions_from_step_5():
    tasks = {
        "a": {"suite": "swarm", "best_law": "snake", "results": {"snake": _row(0.02, 0), "p": _row(0.024, 0.5)}},
        "b": {"suite": "faults", "best_law": "gradient-tangent", "results": {"gradient-tangent": _row(0.01, 0), "p": _row(0.03, 1.5)}},
        "c": {"suite": "beyond", "best_law": "snake", "results": {"snake": _row(0.01, 0), "p": _row(0.01, 0, "error")}},
        "d": {"suite": "3d", "best_law": "snake", "results": {"snake": _row(0.01, 0), "p": _row(0.5, 9)}},
    }
    iqm = {"estimate": 1.1, "low": 1.0, "high": 1.2}
    results = {"tasks": tasks, "aggregate_by_suite": {"swarm": {"p": {"iqm": iqm, "prob_improvement_over_snake": iqm}}}}
    lines = _targets()(results, "p")
    assert lines[0] == "swarm: IQM 1.10 [1.00, 1.20], P(better than the snake) 1.10 [1.00, 1.20]"
    # a within 1.25 (0.024 / 0.02 = 1.2), b over (3x); c did not run and d is not a 2D suite's task
    assert lines[1] == "within 25% of the best law on 1 of 2: a 1.20; over: b 3.00"
    assert lines[2] == "at most 1 collision an episode from step 5 on 1 of 2 (2.00 summed); over: b 1.50 [0.00, 3.00]"
