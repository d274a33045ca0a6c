"""The reproduction harness (baselines.reproduce): its figures checked against values computed
here, independently of it, on a quick run."""

from __future__ import annotations

import os

import numpy as np
import pytest

from baselines import make_policy
from baselines.reproduce import (
    INFORMATION,
    SwarmError,
    claims,
    main,
    run_all,
    swarm_error,
    write_figures,
    write_results,
)
from swarm_env import World, make_config


def test_swarm_error_covers_every_agent() -> None:
    errors = np.array([[0.01, 0.06, 0.00], [0.02, 0.03, 0.04]])
    # mean of all six values, the worst of any agent at any step, one agent ever above 5%
    assert swarm_error(errors) == SwarmError(mean=0.16 / 6, worst=0.06, over_5pct=1, agents=3)
    assert str(swarm_error(errors)) == "2.67% / 6.00% / 1 of 3"
    with pytest.raises(ValueError, match=r"errors shaped \(steps >= 1, agents\), got shape \(0, 3\)"):
        swarm_error(np.zeros((0, 3)))


def _independent_errors(scenario: str, policy: str, steps: int, **overrides) -> tuple[np.ndarray, np.ndarray]:
    """Times and every agent's relative error of a run made here, without the harness."""
    world = World(make_config(scenario, **overrides), num_envs=1)
    world.reset(seed=0)
    pol = make_policy(policy, world)
    times, errors = [], []
    for _ in range(steps):
        world.step(pol.act_batch(world.observe()))
        times.append(world.t[0])
        errors.append(world.sensing.relative_error[0].copy())
    return np.asarray(times), np.asarray(errors)


@pytest.fixture(scope="module")
def quick_runs():
    return run_all(quick=True, progress=False)


def test_claims_are_the_values_of_independent_runs(quick_runs) -> None:
    rows = claims(quick_runs)
    scenarios = {r["scenario"] for r in rows}
    assert scenarios >= {
        "paper_2d_single", "paper_2d_sparsing", "paper_2d_expanding", "paper_2d_swarm", "paper_2d_time_varying",
        "paper_3d_surface", "paper_3d_curve", "paper_3d_time_varying",
    }
    assert {r["information"] for r in rows} == set(INFORMATION) == {"full", "paper"}
    for info in INFORMATION:
        times, err = _independent_errors("paper_2d_swarm", "snake", 120, observe=info)
        k = int(np.argmin(np.abs(times - 0.63)))
        at_arrival = next(r for r in rows if r["claim"].startswith("Figs. 5-6") and r["information"] == info)
        after = next(r for r in rows if r["claim"] == "Fig. 7: every agent for t >= 0.63" and r["information"] == info)
        mine_at, mine_after = at_arrival["values"]["tuned"], after["values"]["tuned"]
        assert mine_at.worst == pytest.approx(err[k].max(), rel=1e-9)
        assert mine_at.over_5pct == int((err[k] > 0.05).sum())
        sel = times >= 0.63 - 1e-9
        assert mine_after.mean == pytest.approx(err[sel].mean(), rel=1e-9)
        assert mine_after.worst == pytest.approx(err[sel].max(), rel=1e-9)
        assert mine_after.over_5pct == int((err[sel].max(axis=0) > 0.05).sum())
        assert mine_after.agents == 25
        # the named agent's row is that agent's figures
        named = next(r for r in rows if r["claim"].startswith("Fig. 7's agent") and r["information"] == info)
        assert named["values"]["tuned"] == pytest.approx((err[sel, 0].mean(), err[sel, 0].max()), rel=1e-9)
    # the paper set withholds grad_C0: its figures differ from the full set's
    full, paper = (next(r for r in rows if r["claim"] == "Fig. 7: every agent for t >= 0.63" and r["information"] == i)
                   for i in ("full", "paper"))
    assert full["values"]["tuned"] != paper["values"]["tuned"]


def test_results_and_figures_are_written(quick_runs, tmp_path) -> None:
    rows = claims(quick_runs)
    write_results(str(tmp_path / "results.md"), rows, [], quick=True)
    text = (tmp_path / "results.md").read_text()
    assert "| scenario | claim | paper | information used | faithful | tuned |" in text
    swarm = next(r for r in rows if r["claim"] == "Fig. 7: every agent for t >= 0.63" and r["information"] == "paper")
    assert f"| {swarm['faithful']} | {swarm['tuned']} |" in text and str(swarm["values"]["tuned"]) == swarm["tuned"]
    figures = write_figures(str(tmp_path), quick_runs)
    for k in range(1, 13):
        assert any(os.path.basename(f).startswith(f"fig{k:02d}_") for f in figures), f"figure {k} missing"
    assert all(os.path.getsize(f) > 1000 for f in figures)


def test_main_cli(tmp_path, capsys) -> None:
    assert main(["--out", str(tmp_path / "out"), "--quick", "--no-progress"]) == 0
    assert "wrote" in capsys.readouterr().out
    assert (tmp_path / "out" / "results.md").exists()


def test_held_out_rows_are_the_values_of_independent_runs(monkeypatch) -> None:
    """The held-out table: each env's figure equals a run made here from the same jittered
    starts (the jitter draws differ per env, so the envs differ), and ``met`` counts the envs
    with no agent off by more than 5%. One entry, 2D, full length (the claim is after t = 1)."""
    from baselines import reproduce
    from swarm_env import episodes

    monkeypatch.setattr(reproduce, "_HELD_OUT", [("tv", "paper_2d_time_varying", {"A0": 0.15}, "snake", False, 1.0)])
    monkeypatch.setattr(reproduce, "INFORMATION", ("paper",))
    (row,) = reproduce.held_out(progress=False)
    world = World(make_config("paper_2d_time_varying", A0=0.15, observe="paper", start_jitter=reproduce.HELD_OUT_JITTER),
                  num_envs=reproduce.HELD_OUT_ENVS)
    run = episodes.run_episodes(world, make_policy("snake", world), seed=reproduce.HELD_OUT_SEED)
    after = run.relative_error[1:][run.t[1:, 0] >= 1.0 - 1e-9]
    assert len({v.mean for v in row["values"]}) == reproduce.HELD_OUT_ENVS  # the starts differ
    for e, value in enumerate(row["values"]):
        assert value.worst == pytest.approx(after[:, e].max(), rel=1e-12)
        assert value.over_5pct == int((after[:, e].max(axis=0) > 0.05).sum())
    assert row["met"] == sum(v.over_5pct == 0 for v in row["values"]) == 4  # every start, every agent within 5%
