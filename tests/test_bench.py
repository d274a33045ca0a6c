"""The benchmark's peers as installed today (mpe2's simple_spread v4 or v3) and its TorchRL row.

Each test is skipped when its peer is missing (``pip install -e ".[bench]"``, ``".[benchmarl]"``).
"""

from __future__ import annotations

import pytest

from benchmarks import bench


def test_simple_spread_of_the_installed_mpe2_runs():
    pytest.importorskip("mpe2")
    env = bench.simple_spread_module().parallel_env(N=3, continuous_actions=True, max_cycles=5)
    env.reset(seed=0)
    env.step({a: env.action_space(a).sample() for a in env.agents})
    assert bench.parallel_mpe2(0.05) > 0


def test_torchrl_row_runs_and_is_tabled():
    pytest.importorskip("torchrl")
    results = bench.run(quick=True, out=None, only=("torchrl",))
    row = results["torchrl_env"]
    assert row["num_envs"] == 64 and row["ours"] > 0 and row["peer"] > 0
    assert row["step_cost_vs_vector"] == pytest.approx(1 / row["ratio"])
    assert "TorchRL env E=64" in bench.table(results)
    assert results["versions"]["torchrl"] is not None


def test_only_names_the_measurements():
    with pytest.raises(ValueError, match="unknown measurement"):
        bench.run(quick=True, out=None, only=("vmas",))


def test_vector_cpu_measures_wall_and_cpu_time():
    from benchmarks.vector_cpu import measure

    r = measure(num_envs=4, steps=3, repeats=1)
    assert r["wall_ms"] > 0 and r["cpu_ms"] >= 0
