"""``swarm-env benchmark``: one protocol for every result of the project.

``swarm-env benchmark --suite S --policies SPEC,... --out DIR`` runs each task of suite ``S``
(:mod:`agents.benchmark.tasks`; ``--list`` prints them) with the random policy, the task's
scripted laws and the given policies (specs of :func:`agents.backends.make_any_policy`:
``pretrained:NAME``, ``ppo:DIR``, ``<spec>+shield``, ...) on the task's held-out episodes, and
writes into ``DIR``:

| file | content |
| --- | --- |
| ``results.json`` | every episode's figures per task and policy, their intervals, the aggregates, the package version, each scenario's version, the env id, the git commit (and whether the checkout had uncommitted changes), and the SHA-256 of each learned policy's weights |
| ``report.md``, ``leaderboard.md``, ``suite_<suite>.md``, ``intervals.png``, ``profiles.png`` | :mod:`agents.benchmark.report` |

``results.json`` (schema 1):

```
{"schema": 1, "package_version", "env_id", "git_commit", "git_dirty", "suite", "quick", "created", "wall_seconds", "jobs",
 "score": {"metric", "scale", "zero", "one", "formula"}, "confidence", "merged_from" and "superseded" (after --from-results),
 "tasks": {name: {"scenario", "scenario_version", "suite", "overrides", "seed", "episodes", "window", "laws",
                  "claim", "best_law",
                  "results": {spec: {"status": "ok" | "n/a", "reason", "weights_sha256" (learned policies),
                                     "observe", "steps", "seconds",
                                     "metrics": {metric: {"estimate", "low", "high"}},
                                     "episodes": {metric: [one value per episode]}}}}},
 "aggregate": {spec: {"tasks", "iqm", "mean", "optimality_gap", "prob_improvement_over_snake", "improvement_tasks"}},
 "aggregate_by_suite": {suite: {spec: ...}}}
```

The metrics are those of :mod:`agents.benchmark.run`; the intervals those of
:mod:`agents.benchmark.stats`. ``--quick`` caps every task at 2 episodes of 30 steps: a smoke run
of the whole pipeline, marked as such, not a result. ``--calibrate`` runs each task's reference
law on pilot episodes and prints the episode count its spread calls for. ``--from-results FILE``
runs nothing: it merges the given ``results.json`` files (each task's policies united: e.g. a
policy run later on one suite, beside the scripted laws of an earlier ``all`` run; the runs must
agree on each shared task's episodes), recomputes the aggregates and writes the result with its
report.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

QUICK_STEPS, QUICK_EPISODES = 30, 2


def build_parser() -> argparse.ArgumentParser:
    from swarm_env.argtypes import positive_int

    p = argparse.ArgumentParser(prog="swarm-env benchmark", description="Run a benchmark suite with confidence intervals.")
    p.add_argument("--suite", default="all", help="paper, swarm, faults, beyond, 3d or all (default)")
    p.add_argument("--policies", default="", help="comma-separated policy specs besides the scripted laws, e.g. pretrained:deepsets_2d_swarm")
    p.add_argument("--out", default="benchmark_out")
    p.add_argument("--list", action="store_true", help="print the tasks and exit")
    p.add_argument("--quick", action="store_true", help=f"smoke run: {QUICK_EPISODES} episodes of {QUICK_STEPS} steps per task")
    p.add_argument("--calibrate", action="store_true", help="print each task's episode count from its reference law's spread")
    p.add_argument("--jobs", type=positive_int, default=None, help="worker processes (default: up to 2, the cores)")
    p.add_argument("--tasks", default="", help="comma-separated task names: only these tasks of the suite")
    p.add_argument("--no-figures", action="store_true")
    p.add_argument("--from-results", default=None, metavar="RESULTS[,RESULTS...]",
                   help="run nothing: merge these results.json files (policies united per task), recompute the aggregates, "
                        "and write the result and its report into --out")
    return p


def calibrate(tasks, jobs: int) -> list[dict]:
    """Each task's reference law on 16 pilot episodes (:data:`~agents.benchmark.tasks.PILOT_SEED`),
    on ``jobs`` worker processes:
    the spread of its mean error and the episode count it calls for (module docstring of
    :mod:`agents.benchmark.tasks`)."""
    import numpy as np

    from agents.benchmark.run import run_jobs
    from agents.benchmark.tasks import PILOT_SEED

    rows = []
    pilots = run_jobs([(task, task.reference, None, 16, PILOT_SEED) for task in tasks], jobs)
    for task, res in zip(tasks, pilots):
        x = np.asarray(res["episodes"]["mean_error"], dtype=float) if res["status"] == "ok" else np.array([np.nan])
        sd, mu = float(np.std(x, ddof=1)), float(np.mean(x))
        need = next((n for n in (8, 16, 32) if 1.96 * sd / np.sqrt(n) <= 0.05 * mu), 32)
        rows.append({"task": task.name, "mean": mu, "sd": sd, "episodes": need,
                     "half_width": 1.96 * sd / np.sqrt(need), "declared": task.episodes})
    return rows


def main(argv: list[str] | None = None) -> int:
    from agents.backends import policy_spec_problem
    from agents.benchmark import report, run
    from agents.benchmark.tasks import suite_tasks, task_table

    parser = build_parser()
    args = parser.parse_args(argv)
    if args.list:
        print(task_table())
        return 0
    if args.from_results:
        import json

        sources = [Path(p.strip()) for p in args.from_results.split(",") if p.strip()]
        missing = [str(p) for p in sources if not p.is_file()]
        if missing or not sources:
            parser.error(f"argument --from-results: no file {', '.join(missing) or repr(args.from_results)}")
        try:
            results = run.aggregates(run.merge([json.loads(p.read_text()) for p in sources]))
        except ValueError as exc:
            parser.error(f"argument --from-results: {exc}")
        path = run.write_results(results, args.out)
        report.write_report(results, args.out, figures=not args.no_figures)
        print(report.leaderboard_markdown(results))
        print(f"wrote {path} and the report in {args.out} (from {', '.join(map(str, sources))})")
        return 0
    try:
        tasks = suite_tasks(args.suite)
    except ValueError as exc:
        parser.error(f"argument --suite: {exc}")
    if args.tasks:
        wanted = [t.strip() for t in args.tasks.split(",") if t.strip()]
        unknown = [w for w in wanted if w not in {t.name for t in tasks}]
        if unknown:
            parser.error(f"argument --tasks: {', '.join(unknown)} not in suite {args.suite!r}; its tasks: {', '.join(t.name for t in tasks)}")
        tasks = [t for t in tasks if t.name in wanted]
    policies = [p.strip() for p in args.policies.split(",") if p.strip()]
    for spec in policies:
        problem = policy_spec_problem(spec)
        if problem:
            parser.error(f"argument --policies: {problem}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        parser.error(f"argument --out: {args.out!r} exists and is not a directory")
    jobs = args.jobs or run.default_jobs()
    if args.calibrate:
        lines = ["| task | reference law | mean error | sd | episodes needed | 95% half-width there | declared |",
                 "| --- | --- | --- | --- | --- | --- | --- |"]
        for task, r in zip(tasks, calibrate(tasks, jobs)):
            lines.append(f"| {r['task']} | {task.reference} | {100 * r['mean']:.3f}% | {100 * r['sd']:.3f}% | {r['episodes']} | "
                         f"{100 * r['half_width']:.3f}% | {r['declared']} |")
        out.mkdir(parents=True, exist_ok=True)
        text = "\n".join(["# Episode counts", "", "`swarm-env benchmark --calibrate`: each task's reference law on 16 pilot "
                          "episodes (another seed than the benchmark's); the smallest of 8, 16, 32 episodes whose 95% "
                          "half-width 1.96 sd / sqrt(n) is at most 5% of the mean, else 32.", "", *lines])
        (out / "calibration.md").write_text(text + "\n")
        print(text)
        return 0
    started = time.perf_counter()
    done = [0]
    total = len(run.jobs_of(tasks, policies))

    def progress(task, spec, res) -> None:
        done[0] += 1
        status = f"{res.get('seconds', 0):.1f} s" if res["status"] == "ok" else f"n/a: {res['reason'][:80]}"
        print(f"[{done[0]}/{total}] {task.name} {spec}: {status}", file=sys.stderr, flush=True)

    raw = run.run_benchmark(tasks, policies, jobs=jobs, steps=QUICK_STEPS if args.quick else None,
                            episodes=QUICK_EPISODES if args.quick else None, progress=progress)
    results = run.summarise(args.suite, tasks, raw, quick=args.quick)
    results["wall_seconds"] = round(time.perf_counter() - started, 1)
    results["jobs"] = jobs
    path = run.write_results(results, out)
    report.write_report(results, out, figures=not args.no_figures)
    print(report.leaderboard_markdown(results))
    print(f"wrote {path} and the report in {out} ({results['wall_seconds']:.0f} s)")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
