"""The benchmark: its intervals, its n/a path, its suites and one end-to-end smoke run."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from agents.benchmark import stats
from agents.benchmark.tasks import SUITES, TASKS, suite_tasks


def test_the_interval_of_a_constant_sample_has_zero_width():
    for interval in (stats.mean_interval([0.25] * 8), stats.aggregate_interval([np.full(4, 1.5), np.full(6, 1.5)], "iqm")):
        assert interval.low == interval.estimate == interval.high
    assert stats.mean_interval([0.25] * 8).estimate == 0.25


def test_the_mean_interval_covers_the_true_mean_in_about_95_percent_of_repeats():
    """Exponential samples of 32 (a skewed law, like an error's), true mean 2, 200 repeats with a
    fixed seed: the BCa interval covers 2 in 95% +- 4% (three binomial standard errors) of them."""
    rng = np.random.default_rng(12345)
    covered = 0
    for k in range(200):
        x = rng.exponential(2.0, size=32)
        ci = stats.mean_interval(x, seed=k)
        covered += ci.low <= 2.0 <= ci.high
    assert abs(covered / 200 - 0.95) <= 0.045, covered


def test_the_stratified_iqm_interval_covers_the_pooled_iqm_of_the_distribution():
    """Three tasks of normal scores (means 0.5, 1, 1.5, sd 0.2, 16 episodes each): the IQM of
    the pooled law is computed by a large sample; the interval covers it in about 95% of 100
    repeats (at least 85: the bootstrap percentile interval is a little narrow at n = 16)."""
    rng = np.random.default_rng(7)
    means = (0.5, 1.0, 1.5)
    truth = float(stats.iqm(np.concatenate([rng.normal(m, 0.2, 200_000) for m in means])))
    covered = 0
    for k in range(100):
        samples = [rng.normal(m, 0.2, 16) for m in means]
        ci = stats.aggregate_interval(samples, "iqm", seed=k)
        covered += ci.low <= truth <= ci.high
    assert covered >= 85, covered


def test_the_definitions_of_agarwal_et_al():
    """IQM: the mean of the middle half; optimality gap: mean shortfall below 1; probability of
    improvement: Mann-Whitney's P(X > Y) + P(X = Y) / 2, averaged over tasks."""
    x = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 100.0])
    assert float(stats.iqm(x)) == pytest.approx(np.mean([2.0, 3.0, 4.0, 5.0]))
    assert float(stats.optimality_gap(np.array([0.5, 1.0, 1.5]))) == pytest.approx(0.5 / 3)
    p = stats.probability_of_improvement([np.array([1.0, 2.0])], [np.array([1.0, 0.0])])
    assert p == pytest.approx((0.5 + 1 + 1 + 1) / 4)
    assert stats.probability_of_improvement([np.ones(3), np.zeros(3)], [np.zeros(3), np.ones(3)]) == pytest.approx(0.5)
    # the score is on log error: 0 at random, 1 at the best law, 2 at the best law's error squared over random's
    scores = stats.normalised_scores(np.array([0.5, 0.1, 0.02, np.sqrt(0.05)]), random_error=0.5, best_error=0.1)
    np.testing.assert_allclose(scores, [0.0, 1.0, 2.0, 0.5])


def test_bad_samples_are_named():
    with pytest.raises(ValueError, match="finite"):
        stats.mean_interval([0.1, float("nan")])
    with pytest.raises(ValueError, match="non-empty"):
        stats.mean_interval([])
    with pytest.raises(ValueError, match="unknown aggregate 'median'"):
        stats.aggregate_interval([np.ones(3)], "median")
    with pytest.raises(ValueError, match="must exceed"):
        stats.normalised_scores(np.ones(2), random_error=0.1, best_error=0.2)


def test_every_suite_has_tasks_and_every_task_a_registered_scenario():
    from swarm_env.scenarios import list_scenarios, make_config

    assert {t.suite for t in TASKS} == set(SUITES)
    assert len(suite_tasks("all")) == len(TASKS)
    for task in TASKS:
        assert task.scenario in list_scenarios()
        make_config(task.scenario, **task.overrides)  # valid overrides
        assert task.episodes >= 8
    # the paper suite holds each claim on both information sets
    paper = suite_tasks("paper")
    assert {t.overrides["observe"] for t in paper} == {"full", "paper"}
    assert len(paper) == 2 * len({t.name.split("/")[0] for t in paper})
    # the swarm suite: N = 10, 25, 50, 100 with the start ring at the N = 25 spacing (0.4 for 25)
    sizes = {t.overrides["n_agents"]: t.overrides["start_radius"] for t in suite_tasks("swarm") if "n_agents" in t.overrides}
    assert sizes == {10: 0.4, 25: 0.4, 50: 0.8, 100: 1.6}
    with pytest.raises(ValueError, match="unknown suite 'everything'"):
        suite_tasks("everything")


def test_a_policy_that_cannot_act_on_a_task_is_na_with_the_reason_and_the_run_goes_on():
    """A 2D learned policy on a 3D task, and on a layout it was not trained on (the paper's
    information set), is n/a with the reason; the scripted laws of the same tasks still run."""
    from agents.benchmark.run import run_benchmark
    from agents.benchmark.tasks import Task

    tasks = [Task("curve", "3d", "paper_3d_curve", {}, episodes=2), Task("paper_set", "swarm", "paper_2d_swarm", {"observe": "paper"}, episodes=2)]
    raw = run_benchmark(tasks, ["pretrained:deepsets_2d_swarm"], steps=6)
    for name in ("curve", "paper_set"):
        res = raw[name]["pretrained:deepsets_2d_swarm"]
        assert res["status"] == "n/a" and res["reason"]
        assert raw[name]["snake"]["status"] == "ok"
        assert np.all(np.isfinite(raw[name]["snake"]["episodes"]["mean_error"]))
    assert "2D" in raw["curve"]["pretrained:deepsets_2d_swarm"]["reason"] or "layout" in raw["curve"]["pretrained:deepsets_2d_swarm"]["reason"]
    assert "layout" in raw["paper_set"]["pretrained:deepsets_2d_swarm"]["reason"]


def test_episode_metrics_cover_every_agent_and_count_collisions_from_step_5():
    """On a hand-made record: the window, the worst agent, the agents off and the collisions
    counted from step 5 on."""
    from types import SimpleNamespace

    from agents.benchmark.run import episode_metrics

    T, E, N = 10, 1, 3
    t = np.tile(np.arange(T + 1)[:, None] * 0.1, (1, E))
    err = np.full((T + 1, E, N), 0.01)
    err[8, 0, 2] = 0.2  # agent 2 is off at t = 0.8 only
    collisions = np.zeros((T + 1, E))
    collisions[1:5] = 2.0  # the start's fault: steps 1-4
    collisions[7] = 1.0
    metrics = {"mean_relative_error": err.mean(axis=-1), "collisions": collisions,
               "min_pair_distance": np.full((T + 1, E), 0.3), "alive": np.full((T + 1, E), N)}
    run = SimpleNamespace(t=t, alive=np.ones((T + 1, E, N), bool), relative_error=err, metrics=metrics)
    m = episode_metrics(run, t0=0.5, t1=None, n_agents=N)
    assert m["window_worst"][0] == pytest.approx(0.2)
    assert m["window_off"][0] == 1
    assert m["final_off"][0] == 0 and m["final_worst"][0] == pytest.approx(0.01)
    assert m["collisions"][0] == 9 and m["collisions_after_5"][0] == 1
    assert m["alive"][0] == 1.0
    m = episode_metrics(run, t0=0.9, t1=None, n_agents=N)  # the window after the excursion
    assert m["window_off"][0] == 0


def test_benchmark_command_writes_results_report_and_figures(tmp_path):
    """``swarm-env benchmark --quick`` on two tasks: results.json holds every policy of every
    task with intervals, the versions and the aggregates; the report and the figures exist."""
    from swarm_cli import main

    out = tmp_path / "bench"
    assert main(["benchmark", "--suite", "swarm", "--tasks", "swarm_n10,moving_a010", "--quick", "--jobs", "1", "--out", str(out)]) == 0
    results = json.loads((out / "results.json").read_text())
    assert results["env_id"] == "swarm_env/Boundary-v3" and results["quick"] is True
    assert set(results["tasks"]) == {"swarm_n10", "moving_a010"}
    task = results["tasks"]["swarm_n10"]
    assert task["scenario_version"] == 0 and task["overrides"]["n_agents"] == 10
    for spec in ("random", "snake", "gradient-tangent"):
        r = task["results"][spec]
        assert r["status"] == "ok" and len(r["episodes"]["mean_error"]) == 2
        m = r["metrics"]["mean_error"]
        assert m["low"] <= m["estimate"] <= m["high"]
    assert set(results["aggregate"]) >= {"snake", "random"}
    assert results["aggregate"]["snake"]["iqm"]["estimate"] > results["aggregate"]["random"]["iqm"]["estimate"]
    assert task["episodes"] == 2  # the quick run's, not the declared 32
    for name in ("report.md", "leaderboard.md", "intervals.png", "profiles.png"):
        assert (out / name).is_file()
    assert "swarm_n10" in (out / "report.md").read_text()
    # --from-results recomputes the same aggregates from the file alone
    again = tmp_path / "again"
    assert main(["benchmark", "--from-results", str(out / "results.json"), "--out", str(again), "--no-figures"]) == 0
    assert json.loads((again / "results.json").read_text())["aggregate"] == results["aggregate"]
    # merging a run of another policy on one of the tasks unites the policies of that task
    more = tmp_path / "more"
    assert main(["benchmark", "--suite", "swarm", "--tasks", "swarm_n10", "--quick", "--jobs", "1", "--out", str(more),
                 "--policies", "pretrained:deepsets_2d_swarm", "--no-figures"]) == 0
    merged = tmp_path / "merged"
    assert main(["benchmark", "--from-results", f"{out / 'results.json'},{more / 'results.json'}", "--out", str(merged), "--no-figures"]) == 0
    m = json.loads((merged / "results.json").read_text())
    assert "pretrained:deepsets_2d_swarm" in m["tasks"]["swarm_n10"]["results"] and "moving_a010" in m["tasks"]
    assert m["aggregate"]["pretrained:deepsets_2d_swarm"]["tasks"] == ["swarm_n10"]
    assert len(m["merged_from"]) == 2
    # a learned policy's row names the weights it measured; a scripted law's has none
    from agents import pretrained

    weights = pretrained.directory("deepsets_2d_swarm") / "policy.safetensors"
    row = m["tasks"]["swarm_n10"]["results"]["pretrained:deepsets_2d_swarm"]
    assert row["weights_sha256"] == hashlib.sha256(weights.read_bytes()).hexdigest()
    assert "weights_sha256" not in m["tasks"]["swarm_n10"]["results"]["snake"]
    assert all("git_dirty" in entry for entry in m["merged_from"])


def test_a_run_on_a_checkout_with_uncommitted_changes_says_so(tmp_path):
    """``git_dirty``: False on a clean checkout, True once a tracked file changes (untracked files
    do not count), None outside git; the report's header and merge line then say so."""
    import shutil
    import subprocess

    from agents.benchmark.report import _header
    from agents.benchmark.run import git_dirty

    if shutil.which("git") is None:
        pytest.skip("no git binary")
    assert git_dirty(tmp_path) is None
    git = ["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run([*git, "init", "-q"], check=True)
    (tmp_path / "a.txt").write_text("a")
    subprocess.run([*git, "add", "a.txt"], check=True)
    subprocess.run([*git, "commit", "-qm", "a"], check=True)
    (tmp_path / "new.txt").write_text("untracked")
    assert git_dirty(tmp_path) is False
    (tmp_path / "a.txt").write_text("b")
    assert git_dirty(tmp_path) is True
    base = {"package_version": "0", "env_id": "e", "created": "c", "git_commit": "0123456789abc"}
    assert "commit 0123456789 with uncommitted changes" in _header({**base, "git_dirty": True})[0]
    assert "uncommitted" not in _header({**base, "git_dirty": False})[0]
    merged = _header({**base, "merged_from": [{"git_commit": "aaaaaaaaaaaa", "git_dirty": True},
                                               {"git_commit": "bbbbbbbbbbbb", "git_dirty": False}]})
    assert "(commits aaaaaaaaaa+uncommitted, bbbbbbbbbb)" in "".join(merged)


def test_a_spec_whose_rows_measured_other_weights_is_not_merged():
    """A shipped name moved to a new model between two runs: its rows of the two runs, on two
    tasks, record different weights, and the merge refuses them by name; the same weights merge."""
    from agents.benchmark.run import merge

    def run(task: str, sha: str) -> dict:
        row = {"status": "ok", "weights_sha256": sha}
        return {"tasks": {task: {"scenario": task, "scenario_version": 0, "overrides": {}, "seed": 1, "episodes": 8,
                                 "results": {"pretrained:m": row, "snake": {"status": "ok"}}}}}

    with pytest.raises(ValueError, match=r"'pretrained:m' measured other weights on task 'b' \(SHA-256 bbbbbbbbbbbb...\) than on 'a'"):
        merge([run("a", "a" * 64), run("b", "b" * 64)])
    merged = merge([run("a", "a" * 64), run("b", "a" * 64)])
    assert set(merged["tasks"]) == {"a", "b"}


def test_benchmark_refuses_bad_flags_before_any_work(capsys):
    from swarm_cli import main

    for argv, words in ((["--suite", "nope"], "unknown suite 'nope'"), (["--policies", "pretrained:nope"], "unknown pretrained policy 'nope'"),
                        (["--suite", "swarm", "--tasks", "gyre"], "gyre not in suite 'swarm'")):
        with pytest.raises(SystemExit) as exc:
            main(["benchmark", *argv])
        assert exc.value.code == 2
        assert words in capsys.readouterr().err


def test_runs_whose_episodes_differ_are_not_merged():
    from agents.benchmark.run import merge

    task = {"scenario": "paper_2d_swarm", "scenario_version": 0, "overrides": {}, "seed": 1, "episodes": 8, "results": {"snake": {}}}
    a = {"tasks": {"t": task}}
    b = {"tasks": {"t": {**task, "seed": 2, "results": {"x": {}}}}}
    with pytest.raises(ValueError, match="task 't' differs between the runs in seed"):
        merge([a, b])
    merged = merge([a, {"tasks": {"t": {**task, "results": {"x": {}, "snake": {"other": 1}}}}}])
    assert merged["tasks"]["t"]["results"] == {"snake": {}, "x": {}}  # the first run's snake kept
    assert a["tasks"]["t"]["results"] == {"snake": {}}  # the inputs untouched


def test_a_task_on_a_newer_scenario_version_replaces_the_older_rows():
    from agents.benchmark.run import merge

    task = {"scenario": "ellipse_2d", "scenario_version": 0, "overrides": {}, "seed": 1, "episodes": 8,
            "results": {"snake": {"v": 0}, "x": {"v": 0}}}
    newer = {**task, "scenario_version": 1, "results": {"snake": {"v": 1}}}
    for runs in ([{"tasks": {"t": task}}, {"tasks": {"t": newer}}], [{"tasks": {"t": newer}}, {"tasks": {"t": task}}]):
        merged = merge(runs)
        assert merged["tasks"]["t"]["scenario_version"] == 1
        assert merged["tasks"]["t"]["results"] == {"snake": {"v": 1}}  # no row of v0 is kept, in either order
        assert merged["superseded"] == ["t: the rows of ellipse_2d-v0 dropped for -v1"]


def test_a_merge_of_merges_lists_every_run_and_names_the_suites():
    from agents.benchmark.run import merge

    def run(suite, commit, name):
        task = {"scenario": "paper_2d_swarm", "scenario_version": 0, "overrides": {}, "seed": 1, "episodes": 8,
                "results": {"snake": {}}}
        return {"suite": suite, "git_commit": commit, "created": "c", "wall_seconds": 1.0, "tasks": {name: task}}

    first = merge([run("swarm", "a", "t1"), run("faults", "b", "t2")])
    assert first["suite"] == "swarm+faults"
    again = merge([run("beyond", "c", "t3"), first])
    assert [e["git_commit"] for e in again["merged_from"]] == ["c", "a", "b"] and again["suite"] == "beyond+swarm+faults"
    assert merge([run("beyond", "c", "t3"), run("all", "d", "t4")])["suite"] == "all"
