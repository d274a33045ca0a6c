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


def test_flow_field_row_is_tabled():
    """``swarm-env bench`` has the flow-carried field's row (issue 17): its figures come from
    benchmarks.flow_step.measure, the paper field's beside it, and their ratio."""
    assert "flow" in bench.TASK_GROUPS
    figures = {"paper_2d_swarm, E = 1": 0.5, "gyre_2d, E = 1": 2.0, "paper_2d_swarm, E = 64": 0.2, "gyre_2d, E = 64": 1.0,
               "gyre_2d / paper_2d_swarm, E = 1": 4.0, "gyre_2d / paper_2d_swarm, E = 64": 5.0}
    text = bench.table({"flow_field_us_per_agent_step": figures})
    assert "flow-carried field gyre_2d, E=1, us per agent-step | 2.00 | 0.50 (paper field, paper_2d_swarm) | 4.0x" in text
    assert "E=64" in text and "5.0x" in text
