"""Smoke test of the step profile (``python -m benchmarks.profile_step``): it runs and its rows add up."""

import math

from benchmarks.profile_step import main, profile


def test_profile_rows_are_positive_and_the_sum_is_the_sum(capsys):
    rows = dict(profile("paper_2d_swarm", num_envs=2, repeats=1, warm_steps=2))
    stages = ["field and target (2 field evaluations per agent)", "k-nearest search", "observation fill", "Euler step", "rewards"]
    assert all(name in rows for name in stages)
    assert all(math.isfinite(v) and v > 0 for v in rows.values())
    assert math.isclose(rows["sum of the stages"], sum(rows[s] for s in stages))
    assert main(["--envs", "2", "--repeats", "1", "--scenario", "paper_3d_surface"]) == 0
    assert "| k-nearest search |" in capsys.readouterr().out
