"""Run the benchmark: every (task, policy) job on its held-out episodes, then the intervals.

:func:`run_job` drives one policy on one task's batch of episodes (one batched
:class:`~swarm_env.world.World`, reset with the task's seed, so every policy sees the same starts)
and returns each episode's figures (:func:`episode_metrics`). :func:`run_benchmark` runs the jobs,
on ``jobs`` worker processes, and :func:`summarise` turns them into ``results.json``'s content:
each task's metrics with intervals, and across tasks the normalised scores' aggregates.

Per-episode figures, every one over **all agents** (dead agents excluded from errors):

| metric | meaning |
| --- | --- |
| ``mean_error`` | relative error of the living agents, mean over agents and every step |
| ``window_error`` | the same over the task's window (the paper's claim window, else the second half) |
| ``window_worst`` | the worst agent's error at any step of the window |
| ``window_off`` | agents off by more than 5% at some step of the window |
| ``final_error``, ``final_worst``, ``final_off`` | at the last step: mean, worst agent, agents off by more than 5% |
| ``collisions`` | agent-steps closer than ``min_distance`` to another agent, over the episode |
| ``collisions_after_5`` | the same from step 5 on (pairs that start too close are the start's fault) |
| ``min_pair_distance`` | the closest two agents came |
| ``alive`` | fraction of agents in the episode at the end |

A policy that cannot act on a task (its layout, its dimension, a missing file) is ``n/a`` with
the reason, and the run goes on.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import time
import warnings
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict
from datetime import datetime, timezone
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from agents.benchmark import stats
from agents.benchmark.tasks import SUITES, Task
from agents.metrics import COLLISIONS_FROM

REACH = 0.05
METRICS = (
    "mean_error", "window_error", "window_worst", "window_off", "final_error", "final_worst", "final_off",
    "collisions", "collisions_after_5", "min_pair_distance", "alive",
)
#: The metric the normalised score is taken on (lower is better), and what the score means.
SCORE_METRIC = "mean_error"
SCORE = {"metric": SCORE_METRIC, "scale": "log", "zero": "random", "one": "the task's best scripted law (lowest mean error)",
         "formula": "log(random / error) / log(random / best law)"}
RANDOM = "random"
SNAKE = "snake"
#: Errors a policy raises when it cannot act on a task (its reason is shown as ``n/a``).
CANNOT_ACT = (ValueError, TypeError, FileNotFoundError, KeyError, NotImplementedError)


def episode_metrics(run: Any, t0: float | None, t1: float | None, n_agents: int) -> dict[str, np.ndarray]:
    """Each episode's figures (module table) of a :class:`~swarm_env.episodes.Episodes` record."""
    t = run.t[1:, 0]
    alive = run.alive[1:]
    err = np.where(alive, run.relative_error[1:], np.nan)  # (T, E, N)
    m = run.metrics
    start = t[len(t) // 2] if t0 is None else t0
    window = (t >= start - 1e-9) & (t <= (np.inf if t1 is None else t1) + 1e-9)
    if not window.any():
        window = np.zeros_like(window)
        window[-1] = True  # a run shorter than the window (--quick): its last step
    # an episode whose agents all left has no error: numpy's all-NaN warnings are expected
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean_t = m["mean_relative_error"][1:]
        in_window = err[window]
        out = {
            "mean_error": np.nanmean(mean_t, axis=0),
            "window_error": np.nanmean(mean_t[window], axis=0),
            "window_worst": np.nanmax(in_window, axis=(0, 2)),
            "window_off": np.sum(np.nanmax(in_window, axis=0) > REACH, axis=-1).astype(float),
            "final_error": np.nanmean(err[-1], axis=-1),
            "final_worst": np.nanmax(err[-1], axis=-1),
            "final_off": np.sum(err[-1] > REACH, axis=-1).astype(float),
            "collisions": m["collisions"][1:].sum(axis=0),
            "collisions_after_5": m["collisions"][COLLISIONS_FROM:].sum(axis=0),
            "min_pair_distance": np.nanmin(np.where(np.isfinite(m["min_pair_distance"]), m["min_pair_distance"], np.nan), axis=0),
            "alive": m["alive"][-1] / n_agents,
        }
    return {k: np.asarray(v, dtype=np.float64) for k, v in out.items()}


def run_job(task: Task, spec: str, steps: int | None = None, episodes: int | None = None, seed: int | None = None) -> dict[str, Any]:
    """One policy on one task: ``{"status": "ok", "observe", "episodes": {metric: [...]}, "seconds"}``,
    or ``{"status": "n/a", "reason"}`` when the policy cannot act on the task."""
    from agents.backends import make_any_policy
    from swarm_env.episodes import run_episodes
    from swarm_env.scenarios import make_config
    from swarm_env.world import World

    started = time.perf_counter()
    config = make_config(task.scenario, **task.overrides)
    n = task.episodes if episodes is None else episodes
    seed = task.seed if seed is None else seed
    world = World(config, num_envs=n)
    try:
        policy = make_any_policy(spec, world, seed=seed)
        run = run_episodes(world, policy, seed=seed, steps=steps)
    except CANNOT_ACT as exc:
        return {"status": "n/a", "reason": _named(f"{type(exc).__name__}: {exc}", spec)}
    metrics = episode_metrics(run, task.t0, task.t1, config.n_agents)
    sha = weights_sha256(spec)
    return {
        "status": "ok",
        "reason": None,
        **({"weights_sha256": sha} if sha else {}),
        "observe": config.observation.kind,
        "episodes": {k: [float(x) if np.isfinite(x) else None for x in v] for k, v in metrics.items()},
        "steps": int(run.steps),
        "seconds": time.perf_counter() - started,
    }


def weights_sha256(spec: str) -> str | None:
    """The SHA-256 of the weights a learned policy's spec loads (``pretrained:NAME``, ``ppo:DIR`` or
    ``ppo:DIR@last``, with or without ``+shield``), as its ``policy.json`` records it (the loader
    refuses weights that do not match it); None for a scripted law or any other form. A result row
    then says which weights it measured, whatever the commit's package held."""
    from agents.warm_start import POLICY_FILE, policy_directory

    try:
        directory = policy_directory(spec.removesuffix("+shield"))
        return str(json.loads((directory / POLICY_FILE).read_text())["weights_sha256"])
    except (ValueError, OSError, KeyError, TypeError):
        return None


def _named(reason: str, spec: str) -> str:
    """``reason`` with a pretrained policy's package folder (which differs per install) named by its spec."""
    prefix, _, name = spec.removesuffix("+shield").partition(":")
    if prefix == "pretrained":
        from agents import pretrained

        reason = reason.replace(str(pretrained.ROOT / name), f"pretrained:{name}")
    return reason


def _worker_init() -> None:
    from agents.runs import set_threads

    set_threads(1)


def _run_job_star(args: tuple) -> dict[str, Any]:
    return run_job(*args)


def jobs_of(tasks: Sequence[Task], policies: Sequence[str]) -> list[tuple[Task, str]]:
    """Every (task, policy) pair: the random policy and the task's laws, then ``policies``."""
    out = []
    for task in tasks:
        for spec in dict.fromkeys((RANDOM, *task.laws, *policies)):
            out.append((task, spec))
    return out


def _cost(task: Task) -> float:
    from swarm_env.scenarios import make_config

    c = make_config(task.scenario, **task.overrides)
    return task.episodes * c.max_cycles * c.n_agents


def run_jobs(jobs_args: Sequence[tuple], jobs: int = 1,
             progress: Callable[[Task, str, dict], None] | None = None) -> list[dict[str, Any]]:
    """``run_job(*args)`` for each of ``jobs_args`` (each starting ``(task, spec, ...)``), on
    ``jobs`` worker processes, longest first so the pool stays busy; the results in the given order."""
    order = sorted(range(len(jobs_args)), key=lambda i: -_cost(jobs_args[i][0]))
    results: list[dict[str, Any]] = [{} for _ in jobs_args]

    def done(i: int, res: dict[str, Any]) -> None:
        results[i] = res
        if progress:
            progress(jobs_args[i][0], jobs_args[i][1], res)

    if jobs <= 1:
        _worker_init()
        for i in order:
            done(i, run_job(*jobs_args[i]))
    else:
        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn"), initializer=_worker_init) as pool:
            for i, res in zip(order, pool.map(_run_job_star, [jobs_args[i] for i in order])):
                done(i, res)
    return results


def run_benchmark(
    tasks: Sequence[Task],
    policies: Sequence[str] = (),
    jobs: int = 1,
    steps: int | None = None,
    episodes: int | None = None,
    progress: Callable[[Task, str, dict], None] | None = None,
) -> dict[str, dict[str, dict[str, Any]]]:
    """Run every job of :func:`jobs_of`; returns ``{task name: {policy: job result}}`` in task
    order. ``steps`` and ``episodes`` cap every task (the ``--quick`` smoke run)."""
    pairs = jobs_of(tasks, policies)
    results = run_jobs([(task, spec, steps, episodes) for task, spec in pairs], jobs, progress)
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for (task, spec), res in zip(pairs, results):
        out.setdefault(task.name, {})[spec] = res
    return out


# ------------------------------------------------------------------------------ the figures
def _intervals(episodes: dict[str, list[float]], seed: int) -> dict[str, dict[str, float]]:
    out = {}
    for k, values in episodes.items():
        x = np.asarray([np.nan if v is None else v for v in values], dtype=np.float64)
        x = x[np.isfinite(x)]
        out[k] = stats.mean_interval(x, seed).as_dict() if x.size else {"estimate": None, "low": None, "high": None}
    return out


def best_law(laws: Sequence[str], results: dict[str, dict[str, Any]]) -> str | None:
    """Of the scripted ``laws``, the one with the lowest mean :data:`SCORE_METRIC` in ``results``
    (a task's ``{spec: result}``), or None."""
    means = {
        law: results[law]["metrics"][SCORE_METRIC]["estimate"]
        for law in laws
        if results.get(law, {}).get("status") == "ok" and results[law]["metrics"][SCORE_METRIC]["estimate"] is not None
    }
    return min(means, key=means.get) if means else None


def task_scores(task: dict[str, Any]) -> dict[str, np.ndarray]:
    """Per policy, a task's (an entry of ``results.json``'s ``tasks``) per-episode normalised
    scores (:func:`agents.benchmark.stats.normalised_scores`); empty if the task cannot normalise."""
    results = task["results"]
    best = best_law(task["laws"], results)
    rnd = results.get(RANDOM, {})
    if best is None or rnd.get("status") != "ok":
        return {}
    r, b = rnd["metrics"][SCORE_METRIC]["estimate"], results[best]["metrics"][SCORE_METRIC]["estimate"]
    if r is None or not r > b > 0:
        return {}
    out = {}
    for spec, res in results.items():
        if res.get("status") == "ok":
            x = np.asarray([np.nan if v is None else v for v in res["episodes"][SCORE_METRIC]], dtype=np.float64)
            x = x[np.isfinite(x)]
            if x.size:
                out[spec] = stats.normalised_scores(x, r, b)
    return out


def aggregate(tasks: dict[str, dict[str, Any]], seed: int = 0) -> dict[str, dict[str, Any]]:
    """Per policy, over the tasks (``results.json``'s entries) it could act on: IQM, mean and
    optimality gap of the normalised scores, the probability of improvement over the snake, each
    with its interval, and the tasks counted."""
    scores = {name: task_scores(t) for name, t in tasks.items()}
    policies = list(dict.fromkeys(p for s in scores.values() for p in s))
    out: dict[str, dict[str, Any]] = {}
    for spec in policies:
        names = [n for n, s in scores.items() if spec in s]
        samples = [scores[n][spec] for n in names]
        entry: dict[str, Any] = {"tasks": names}
        for name in stats.AGGREGATES:
            entry[name] = stats.aggregate_interval(samples, name, seed).as_dict()
        both = [n for n in names if SNAKE in scores[n]]
        entry["prob_improvement_over_snake"] = (
            stats.improvement_interval([scores[n][spec] for n in both], [scores[n][SNAKE] for n in both], seed).as_dict()
            if both else None
        )
        entry["improvement_tasks"] = both
        out[spec] = entry
    return out


def aggregates(results: dict[str, Any]) -> dict[str, Any]:
    """``results`` with its ``aggregate`` and ``aggregate_by_suite`` (re)computed from its tasks:
    after a run, or on a ``results.json`` read back (``swarm-env benchmark --from-results``)."""
    tasks = results["tasks"]
    suites = [s for s in SUITES if any(t["suite"] == s for t in tasks.values())]
    results["score"] = SCORE
    results["aggregate"] = aggregate(tasks)
    results["aggregate_by_suite"] = (
        {s: aggregate({n: t for n, t in tasks.items() if t["suite"] == s}) for s in suites} if len(suites) > 1 else {}
    )
    for task in tasks.values():
        task["best_law"] = best_law(task["laws"], task["results"])
    return results


def merge(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One ``results.json`` content from several runs' (e.g. more policies run later on some
    suites): each task's policies united, the first run's kept where two ran the same policy. The
    runs must agree on every shared task's scenario, overrides, seed and episode count (so every
    policy saw the same episodes); ``ValueError`` names the first that does not. A task measured on
    two versions of its scenario keeps the newer version's rows only (the older measured another
    env), and ``superseded`` lists what was dropped. A spec whose rows record different
    ``weights_sha256`` is a ``ValueError``. The aggregates are not recomputed here
    (:func:`aggregates`)."""
    import copy

    if not runs:
        raise ValueError("merge needs at least one results.json")
    out = copy.deepcopy(runs[0])
    # a run that is itself a merge contributes the runs it was merged from
    out["merged_from"] = [entry for r in runs for entry in r.get("merged_from")
                          or [{k: r.get(k) for k in ("suite", "git_commit", "git_dirty", "created", "wall_seconds")}]]
    suites = [str(entry["suite"]) for entry in out["merged_from"] if entry.get("suite")]
    out["suite"] = "all" if "all" in suites else "+".join(dict.fromkeys(suites)) or out.get("suite")
    out["superseded"] = [line for r in runs for line in r.get("superseded", [])]
    keys = ("scenario", "scenario_version", "overrides", "seed", "episodes")
    for run in runs[1:]:
        for name, task in run["tasks"].items():
            mine = out["tasks"].setdefault(name, copy.deepcopy(task))
            old, new = mine["scenario_version"], task["scenario_version"]
            if mine["scenario"] == task["scenario"] and old != new:
                out["superseded"].append(
                    f"{name}: the rows of {task['scenario']}-v{min(old, new)} dropped for -v{max(old, new)}")
                if new > old:
                    out["tasks"][name] = copy.deepcopy(task)
                continue
            differ = [k for k in keys if mine[k] != task[k]]
            if differ:
                raise ValueError(f"task {name!r} differs between the runs in {', '.join(differ)}: they cannot be merged")
            for spec, res in task["results"].items():
                mine["results"].setdefault(spec, copy.deepcopy(res))
    # one spec, one set of weights: a shipped name that moved to another model between two runs
    # would pool two policies into one aggregate (rows from before weights_sha256 was recorded
    # cannot be checked)
    seen: dict[str, tuple[str, str]] = {}
    for name, task in out["tasks"].items():
        for spec, res in task["results"].items():
            if (sha := res.get("weights_sha256")) is None:
                continue
            first_sha, first_task = seen.setdefault(spec, (sha, name))
            if sha != first_sha:
                raise ValueError(f"{spec!r} measured other weights on task {name!r} (SHA-256 {sha[:12]}...) than on "
                                 f"{first_task!r} ({first_sha[:12]}...): rerun it on every task, or give the old model "
                                 "another name")
    return out


_CHECKOUT = Path(__file__).resolve().parents[2]


def _git_commit() -> str | None:
    try:
        return subprocess.run(["git", "-C", str(_CHECKOUT), "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def git_dirty(root: Path | None = None) -> bool | None:
    """True when the checkout at ``root`` (default: this package's) has uncommitted changes to tracked
    files, so that ``git_commit`` alone does not say what ran; None outside a git checkout."""
    try:
        out = subprocess.run(["git", "-C", str(root or _CHECKOUT), "status", "--porcelain", "--untracked-files=no"],
                             capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    return bool(out.strip())


def summarise(suite: str, tasks: Sequence[Task], raw: dict[str, dict[str, dict[str, Any]]], quick: bool = False) -> dict[str, Any]:
    """``results.json``'s content from the jobs' results (schema: :mod:`agents.benchmark`)."""
    import swarm_env
    from swarm_env import versions

    task_entries: dict[str, Any] = {}
    for k, task in enumerate(tasks):
        results = {}
        for spec, res in raw[task.name].items():
            entry = {"status": res["status"], "reason": res.get("reason")}
            if res.get("weights_sha256"):
                entry["weights_sha256"] = res["weights_sha256"]
            if res["status"] == "ok":
                entry.update(observe=res["observe"], steps=res["steps"], seconds=round(res["seconds"], 2),
                             metrics=_intervals(res["episodes"], seed=k), episodes=res["episodes"])
            results[spec] = entry
        ran = [len(r["episodes"][SCORE_METRIC]) for r in results.values() if r["status"] == "ok"]
        task_entries[task.name] = {
            "scenario": task.scenario,
            "scenario_version": versions.scenario_version(task.scenario),
            "suite": task.suite,
            "overrides": dict(task.overrides),
            "seed": task.seed,
            "episodes": max(ran, default=task.episodes),  # fewer than declared in a --quick run
            "window": [task.t0, task.t1],
            "laws": list(task.laws),
            "claim": asdict(task.claim) if task.claim else None,
            "results": results,
        }
    return aggregates({
        "schema": 1,
        "package_version": swarm_env.__version__,
        "env_id": versions.ENV_ID,
        "git_commit": _git_commit(),
        "git_dirty": git_dirty(),
        "suite": suite,
        "quick": quick,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "confidence": stats.CONFIDENCE,
        "tasks": task_entries,
    })


def write_results(results: dict[str, Any], out: str | Path) -> Path:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.json"
    text = json.dumps(results, indent=1, allow_nan=False, default=_finite)
    # one line per list of numbers (an episode column), so the file reads and diffs by metric
    text = re.sub(r"\[\s*([-0-9.eE+null,\s]*?)\s*\]", lambda m: "[" + re.sub(r"\s+", " ", m.group(1)) + "]", text)
    path.write_text(text + "\n")
    return path


def _finite(x: Any) -> Any:
    raise TypeError(f"not JSON-serialisable: {x!r}")


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))
