"""The benchmark's Markdown report, leaderboard and figures, from ``results.json``'s content.

| file | content |
| --- | --- |
| ``report.md`` | per suite, one table per task (every policy: its metrics with 95% intervals, or ``n/a`` and why), then the aggregates across the suite's tasks |
| ``leaderboard.md`` | the policies ranked by the IQM of their normalised score, per suite |
| ``suite_<suite>.md`` | one suite's part of the report, with the run's header (the guides of the site include them) |
| ``intervals.png`` | IQM, mean, optimality gap and probability of improvement over the snake, with intervals (per suite) |
| ``profiles.png`` | performance profiles: the fraction of (task, episode) scores above each threshold (per suite) |
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from agents.benchmark.tasks import window_text

PERCENT = {"mean_error", "window_error", "window_worst", "final_error", "final_worst", "alive"}
#: The columns of a task's table (metric, header).
COLUMNS = (
    ("mean_error", "mean error"),
    ("window_error", "error in window"),
    ("final_worst", "worst agent at end"),
    ("final_off", "agents off at end"),
    ("collisions", "collisions"),
    ("collisions_after_5", "collisions from step 5"),
    ("alive", "alive"),
)
AGGREGATE_COLUMNS = (
    ("iqm", "IQM"),
    ("mean", "mean"),
    ("optimality_gap", "optimality gap"),
    ("prob_improvement_over_snake", "P(better than snake)"),
)


def fmt(metric: str, m: Mapping[str, Any] | None) -> str:
    """``estimate [low, high]``, in % for errors and fractions."""
    if not m or m.get("estimate") is None:
        return "-"
    scale, unit, digits = (100.0, "%", 2) if metric in PERCENT else (1.0, "", 3 if metric in ("min_pair_distance",) else 2)
    e, lo, hi = (scale * m[k] for k in ("estimate", "low", "high"))
    if lo == hi == e:
        return f"{e:.{digits}f}{unit}"
    return f"{e:.{digits}f}{unit} [{lo:.{digits}f}, {hi:.{digits}f}]"


def task_table(task: Mapping[str, Any]) -> list[str]:
    """The Markdown rows of one task of ``results.json``."""
    head = "| policy | observation | " + " | ".join(h for _, h in COLUMNS) + " |"
    lines = [head, "|" + " --- |" * (len(COLUMNS) + 2)]
    for spec, r in task["results"].items():
        if r["status"] != "ok":
            lines.append(f"| {spec} | n/a | {r['reason']} |" + " |" * (len(COLUMNS) - 1))
            continue
        best = " (best law)" if spec == task.get("best_law") else ""
        cells = [fmt(m, r["metrics"].get(m)) for m, _ in COLUMNS]
        lines.append(f"| {spec}{best} | {r['observe']} | " + " | ".join(cells) + " |")
    return lines


def aggregate_table(agg: Mapping[str, Any], ranked: bool = False) -> list[str]:
    """The policies' aggregates, best IQM first (``ranked``: with a rank column)."""
    head = ["rank"] * ranked + ["policy", "tasks", *(h for _, h in AGGREGATE_COLUMNS)]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    rows = sorted(agg.items(), key=lambda kv: -kv[1]["iqm"]["estimate"])
    for rank, (spec, a) in enumerate(rows, 1):
        cells = [str(rank)] * ranked + [spec, str(len(a["tasks"])), *(fmt(k, a.get(k)) for k, _ in AGGREGATE_COLUMNS)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _header(results: Mapping[str, Any]) -> list[str]:
    commit = (results.get("git_commit") or "unknown")[:10] + (" with uncommitted changes" if results.get("git_dirty") else "")
    return [
        f"swarm_env {results['package_version']} ({results['env_id']}), commit {commit}, {results['created']}"
        + (" — **quick smoke run, not a result**" if results.get("quick") else ""),
        "",
        "Every figure is the mean over the task's held-out episodes with its 95% bootstrap interval "
        "(`swarm-env benchmark`; `agents.benchmark.stats`). Errors are relative errors over all agents. "
        "Normalised score: 0 for the random policy, 1 for the task's best scripted law, on the log of the mean "
        "error (`log(random / error) / log(random / best law)`); "
        "aggregates pool every (task, episode) score, with stratified-bootstrap intervals (Agarwal et al. 2021).",
        "",
    ] + (_merge_line(results) if results.get("merged_from") else [])


def _merge_line(results: Mapping[str, Any]) -> list[str]:
    """What a merged ``results.json`` came from, and which older rows it dropped."""
    commits = sorted({(r.get("git_commit") or "unknown")[:10] + ("+uncommitted" if r.get("git_dirty") else "")
                      for r in results["merged_from"]})
    dropped = results.get("superseded", [])
    return [f"Merged from {len(results['merged_from'])} runs (commits {', '.join(commits)})"
            + ("; " + "; ".join(dropped) if dropped else "") + ".", ""]


def _suites(results: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    by_suite = results.get("aggregate_by_suite") or {}
    if by_suite:
        return [*by_suite.items(), ("all", results["aggregate"])]
    return [(results["suite"], results["aggregate"])]


def suite_markdown(results: Mapping[str, Any], suite: str, level: int = 3) -> list[str]:
    """One suite's task tables (headings at ``level``) and its aggregates, as Markdown lines."""
    h = "#" * level
    lines: list[str] = []
    for name, task in results["tasks"].items():
        if task["suite"] != suite:
            continue
        over = ", ".join(f"{k}={v!r}" for k, v in task["overrides"].items())
        window = window_text(*task["window"])
        lines += [f"{h} {name}", "",
                  f"`{task['scenario']}-v{task['scenario_version']}`" + (f" ({over})" if over else "")
                  + f"; {task['episodes']} episodes, seed {task['seed']}; window {window}."
                  + (f" The paper: {task['claim']['text']}." if task.get("claim") else ""), ""]
        lines += task_table(task) + [""]
    agg = dict(_suites(results)).get(suite)
    if agg:
        lines += [f"{h} Across the tasks of `{suite}`", ""] + aggregate_table(agg) + [""]
    return lines


def report_markdown(results: Mapping[str, Any]) -> str:
    lines = [f"# Benchmark: suite `{results['suite']}`", "", *_header(results)]
    for suite, agg in _suites(results):
        if suite != "all":
            lines += [f"## Suite `{suite}`", ""] + suite_markdown(results, suite)
        else:
            lines += ["## Across every task", ""] + aggregate_table(agg) + [""]
    return "\n".join(lines)


def leaderboard_markdown(results: Mapping[str, Any]) -> str:
    """The policies ranked by the IQM of their normalised score, per suite."""
    lines = ["# Leaderboard", "", *_header(results),
             "Ranked by the IQM of the normalised score (above 1: better than the best scripted law of each "
             "task). A policy is ranked on the tasks it can act on (`tasks`); the per-task figures are in "
             "[the report](report.md).", ""]
    for suite, agg in _suites(results):
        lines += [f"## `{suite}`", "", *aggregate_table(agg, ranked=True), ""]
    return "\n".join(lines)


def plot_intervals(results: Mapping[str, Any], path: str | Path) -> None:
    """One panel per aggregate: each policy's estimate and interval, one row of panels per suite."""
    from swarm_env.render import _pyplot

    plt = _pyplot()
    suites = _suites(results)
    colour = _colours(results)
    fig, axes = plt.subplots(len(suites), len(AGGREGATE_COLUMNS), figsize=(3.2 * len(AGGREGATE_COLUMNS), 0.5 + 0.35 * max(
        len(a) for _, a in suites) * len(suites) + 0.8 * len(suites)), squeeze=False)
    for row, (suite, agg) in enumerate(suites):
        names = sorted(agg, key=lambda s: agg[s]["iqm"]["estimate"])
        for col, (key, title) in enumerate(AGGREGATE_COLUMNS):
            ax = axes[row, col]
            for y, spec in enumerate(names):
                m = agg[spec].get(key)
                if m:
                    ax.plot([m["low"], m["high"]], [y, y], lw=5, alpha=0.5, color=colour[spec])
                    ax.plot([m["estimate"]], [y], "|", color="k", ms=10)
            ax.set_yticks(range(len(names)))
            ax.set_yticklabels(names if col == 0 else [], fontsize=7)
            ax.set_title(f"{title} ({suite})", fontsize=8)
            ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)


def _colours(results: Mapping[str, Any]) -> dict[str, str]:
    """One colour per policy, the same in every panel and figure."""
    specs = sorted({spec for task in results["tasks"].values() for spec in task["results"]})
    return {spec: f"C{k % 10}" for k, spec in enumerate(specs)}


def plot_profiles(results: Mapping[str, Any], path: str | Path) -> None:
    """Performance profiles: for each policy, the fraction of its pooled (task, episode)
    normalised scores above each threshold tau (Agarwal et al., Sec. 4.1), per suite."""
    import numpy as np

    from agents.benchmark.run import task_scores
    from swarm_env.render import _pyplot

    plt = _pyplot()
    suites = _suites(results)
    colour = _colours(results)
    cols = min(3, len(suites))
    rows = -(-len(suites) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows), squeeze=False)
    for ax in axes.ravel()[len(suites):]:
        ax.set_visible(False)
    taus = np.linspace(0.0, 1.5, 151)
    for k, (suite, _) in enumerate(suites):
        ax = axes[k // cols, k % cols]
        pooled: dict[str, list[np.ndarray]] = {}
        for task in results["tasks"].values():
            if suite != "all" and task["suite"] != suite:
                continue
            for spec, s in task_scores(task).items():
                pooled.setdefault(spec, []).append(s)
        for spec, parts in sorted(pooled.items()):
            x = np.concatenate(parts)
            ax.plot(taus, (x[None, :] > taus[:, None]).mean(axis=1), label=spec, color=colour[spec], lw=1.2)
        ax.set_xlabel("normalised score tau")
        ax.set_ylabel("fraction of episodes with score > tau")
        ax.set_title(suite, fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)


def write_report(results: Mapping[str, Any], out: str | Path, figures: bool = True) -> list[Path]:
    """Write ``report.md``, ``leaderboard.md`` and (``figures``) the two plots into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "report.md", out / "leaderboard.md"]
    paths[0].write_text(report_markdown(results) + "\n")
    paths[1].write_text(leaderboard_markdown(results) + "\n")
    for suite, _ in _suites(results):
        if suite != "all":
            paths.append(out / f"suite_{suite}.md")
            paths[-1].write_text("\n".join([*_header(results), *suite_markdown(results, suite)]) + "\n")
    if figures and any(agg for _, agg in _suites(results)):
        plot_intervals(results, out / "intervals.png")
        plot_profiles(results, out / "profiles.png")
        paths += [out / "intervals.png", out / "profiles.png"]
    return paths
