"""The worlds past the paper: a blob carried by the double gyre, and a boundary that splits and
merges. ``python -m baselines.beyond --out DIR`` (or ``swarm-env beyond``) runs each scenario
with each scripted law through the episode loop (:func:`swarm_env.episodes.run_episodes`) and
writes

| file | content |
| --- | --- |
| ``results.md`` | per scenario and law (and the observation it used): error over all agents, coverage per component, time to re-cover after a split; the gyre's laws on other blobs (:data:`GYRE_LAWS` on ``random_gyre_2d``, :data:`GYRE_SEEDS`); then the snake on the fixed ring against the snake on sensed links on the paper's 2D scenarios (:data:`PAPER_RUNS`) |
| ``boundary_length.png`` | the length of ``C = c0`` over time, per scenario |
| ``components.png`` | loops, loops tracked and the worst loop's coverage over time (``split_merge_2d``) |
| ``<scenario>.gif`` | the swarm on the deforming boundary (first law); ``split_merge_2d_sensed.gif``: the snake on sensed links; ``gyre_2d_snake.gif``: the snake with its lengths scaled to the blob (:data:`GYRE_SNAKE`) |

Figures cover all agents: the swarm's mean relative error, the worst agent's, and how many end
more than 5% off. "Re-covered" after a split means every loop has an agent within 5% of it and
coverage at least 0.5 (:mod:`swarm_env.components`); the time is counted from the first step
with more loops than before.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baselines.policies import make_policy
from swarm_env import episodes
from swarm_env.scenarios import make_config
from swarm_env.world import World

#: The tuned snake's lengths are set for the paper's circle of radius 2: the sparsing length ``lr``
#: 0.5 and cutoff 0.3, the contact radius 0.1 and the governor's safe distance 0.06. The gyre's
#: blob has radius 0.25, so its snake divides them by 8, and the push ``cr / lr`` by 8 too (``cr``
#: 5 -> 5 / 64). With the circle's lengths every agent on the small blob pushes every other off it
#: (mean error 33%); the ring's ``h`` and gains are unchanged. Also run on other blobs
#: (:func:`run_gyre_seeds`).
GYRE_SNAKE: dict[str, float] = {"lr": 0.5 / 8, "cutoff": 0.3 / 8, "contact_radius": 0.1 / 8,
                                "safe_distance": 0.06 / 8, "cr": 5.0 / 64}
#: (scenario, overrides, law, topology override or None[, the law's constants and their label])
RUNS: list[tuple] = [
    ("gyre_2d", {}, "gradient-tangent", "none"),
    ("gyre_2d", {}, "snake", None),
    ("gyre_2d", {}, "snake", "sensed"),
    ("gyre_2d", {}, "snake", None, GYRE_SNAKE, "snake, lengths / 8"),
    ("gyre_2d", {}, "snake", "sensed", GYRE_SNAKE, "snake, lengths / 8"),
    ("split_merge_2d", {}, "gradient-tangent", "none"),
    ("split_merge_2d", {}, "snake", None),
    ("split_merge_2d", {}, "snake", "sensed"),
]
#: The paper's 2D swarm scenarios (and its four fault variants), for the snake on its fixed ring
#: against the snake on sensed links (topology ``sensed``): nothing should be lost there.
PAPER_SCENARIOS = (
    "paper_2d_swarm", "paper_2d_time_varying", "paper_2d_swarm_noisy", "paper_2d_swarm_failures",
    "paper_2d_swarm_lag", "paper_2d_swarm_lossy",
)
PAPER_RUNS: list[tuple[str, str]] = [(s, topology) for s in PAPER_SCENARIOS for topology in ("ring", "sensed")]
#: What each law reads of the observation.
INFORMATION = {
    "gradient-tangent": "C, grad C, C0, grad C0, proximity",
    "snake": "C, grad C, C0, grad C0, links, proximity",
}
SETTLE = 1.0  # the error is measured from t = 1 on (the agents start inside the blob / the ring)
RECOVERED_COVERAGE = 0.5


@dataclass
class Result:
    """The figures of one run."""

    scenario: str
    law: str
    topology: str
    information: str
    mean_error: float
    worst_error: float
    off_at_end: int
    n_agents: int
    mean_worst_coverage: float
    tracked_fraction: float
    recover_times: list[float]
    record: episodes.Episodes


def run(scenario: str, overrides: dict, law: str, topology: str | None, constants: dict | None = None,
        label: str | None = None, steps: int | None = None) -> Result:
    """One scenario with one law (with ``constants`` for its constructor, and shown as ``label``);
    ``topology`` swaps the scenario's (e.g. ``"sensed"``)."""
    config = make_config(scenario, **overrides, **({"topology": topology} if topology else {}))
    world = World(config)
    record = episodes.run_episodes(world, make_policy(law, world, **(constants or {})), seed=0, steps=steps,
                                   target_metrics=True)
    t = record.t[:, 0]
    late = t >= SETTLE
    alive = record.alive[:, 0]
    err = np.where(alive, record.relative_error[:, 0], np.nan)
    m = {k: v[:, 0] for k, v in record.metrics.items()}
    comps, tracked, worst_cov = m["components"], m["components_tracked"], m["worst_component_coverage"]
    recover: list[float] = []
    for i in np.flatnonzero(np.diff(comps) > 0) + 1:  # a split: more loops than the step before
        ok = (tracked[i:] >= comps[i:]) & (worst_cov[i:] >= RECOVERED_COVERAGE)
        recover.append(float(t[i + np.argmax(ok)] - t[i]) if ok.any() else float("inf"))
    final = err[-1][alive[-1]]
    return Result(
        scenario=scenario, law=label or law, topology=config.topology.kind,
        information=INFORMATION[law],
        mean_error=float(np.nanmean(np.nanmean(err[late], axis=1))), worst_error=float(np.nanmax(err[late])),
        off_at_end=int((final > 0.05).sum() + (~alive[-1]).sum()), n_agents=config.n_agents,
        mean_worst_coverage=float(np.mean(worst_cov[late])),
        tracked_fraction=float(np.mean(tracked[late] / np.maximum(comps[late], 1))),
        recover_times=recover, record=record,
    )


@dataclass
class PaperResult:
    """The snake on one paper scenario with one topology; errors over all agents from t = 1."""

    scenario: str
    topology: str
    mean_error: float
    worst_error: float
    off_at_end: int
    lost: int
    n_agents: int
    mean_coverage: float
    final_coverage: float


def run_paper(scenario: str, topology: str, steps: int | None = None) -> PaperResult:
    """The tuned snake on ``scenario`` with ``topology`` (``"ring"`` or ``"sensed"``)."""
    config = make_config(scenario, topology=topology)
    world = World(config)
    record = episodes.run_episodes(world, make_policy("snake", world), seed=0, steps=steps)
    late = record.t[:, 0] >= SETTLE
    alive = record.alive[:, 0]
    err = np.where(alive, record.relative_error[:, 0], np.nan)
    final = err[-1][alive[-1]]
    coverage = record.metrics["coverage"][:, 0]
    return PaperResult(
        scenario=scenario, topology=topology,
        mean_error=float(np.nanmean(np.nanmean(err[late], axis=1))), worst_error=float(np.nanmax(err[late])),
        off_at_end=int((final > 0.05).sum()), lost=int((~alive[-1]).sum()), n_agents=config.n_agents,
        mean_coverage=float(coverage[late].mean()), final_coverage=float(coverage[-1]),
    )


#: The gyre's laws on other blobs: ``random_gyre_2d``, one random blob per seed.
GYRE_SEEDS = tuple(range(1, 7))
#: (law, topology override or None, constants or None, label)
GYRE_LAWS: list[tuple] = [
    ("gradient-tangent", "none", None, "gradient-tangent"),
    ("snake", None, None, "snake"),
    ("snake", None, GYRE_SNAKE, "snake, lengths / 8"),
]


def run_gyre_seeds(steps: int | None = None) -> list[dict]:
    """Each of :data:`GYRE_LAWS` on ``random_gyre_2d`` for every seed of :data:`GYRE_SEEDS`: the
    means over the seeds of the mean error (t >= 1, all agents), that error before the filament
    beads (1 <= t < 5), the agents off by more than 5% (or lost) at the end, and the coverage."""
    rows = []
    for law, topology, constants, label in GYRE_LAWS:
        figures = []
        for seed in GYRE_SEEDS:
            config = make_config("random_gyre_2d", **({"topology": topology} if topology else {}))
            world = World(config)
            record = episodes.run_episodes(world, make_policy(law, world, **(constants or {})), seed=seed, steps=steps)
            t, alive = record.t[:, 0], record.alive[:, 0]
            err = np.where(alive, record.relative_error[:, 0], np.nan)
            final = err[-1][alive[-1]]
            figures.append((np.nanmean(np.nanmean(err[t >= SETTLE], axis=1)),
                            np.nanmean(np.nanmean(err[(t >= SETTLE) & (t < 5.0)], axis=1)),
                            (final > 0.05).sum() + (~alive[-1]).sum(), record.metrics["coverage"][t >= SETTLE, 0].mean()))
        mean, early, off, coverage = (float(np.mean(column)) for column in zip(*figures))
        rows.append({"law": label, "mean_error": mean, "early_error": early, "off_at_end": off, "coverage": coverage})
    return rows


def gyre_seeds_table(rows: Sequence[dict]) -> str:
    lines = [
        "| law | mean error (t >= 1) | mean error (1 <= t < 5) | off > 5% at end (of 25) | coverage (mean, t >= 1) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(f"| {r['law']} | {100 * r['mean_error']:.2f}% | {100 * r['early_error']:.2f}% | "
                     f"{r['off_at_end']:.1f} | {r['coverage']:.2f} |")
    return "\n".join(lines)


def paper_table(results: Sequence[PaperResult]) -> str:
    rows = [
        "| scenario | links | mean error (t >= 1) | worst agent (t >= 1) | off > 5% at end | lost (failed or left) | coverage (mean, t >= 1) | coverage at end |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in results:
        rows.append(
            f"| {r.scenario} | {r.topology} | {100 * r.mean_error:.2f}% | {100 * r.worst_error:.2f}% | "
            f"{r.off_at_end} of {r.n_agents - r.lost} | {r.lost} | {r.mean_coverage:.2f} | {r.final_coverage:.2f} |"
        )
    return "\n".join(rows)


def table(results: Sequence[Result]) -> str:
    rows = [
        "| scenario | law | links | information used | mean error (t >= 1) | worst agent (t >= 1) | off > 5% at end | worst loop's coverage (mean) | loops tracked | splits: re-covered, time to re-cover (median, worst) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in results:
        times = np.asarray(r.recover_times)
        done = times[np.isfinite(times)]
        recover = (
            f"{len(times)}: {len(done)}, {np.median(done):.2f} / {done.max():.2f}" if len(done) else f"{len(times)}: 0"
        ) if len(times) else "no split"
        rows.append(
            f"| {r.scenario} | {r.law} | {r.topology} | {r.information} | {100 * r.mean_error:.2f}% | "
            f"{100 * r.worst_error:.2f}% | {r.off_at_end} of {r.n_agents} | {r.mean_worst_coverage:.2f} | "
            f"{100 * r.tracked_fraction:.0f}% | {recover} |"
        )
    return "\n".join(rows)


def _plots(results: Sequence[Result], out: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for ax, scenario in zip(axes, ("gyre_2d", "split_merge_2d")):
        r = next(r for r in results if r.scenario == scenario)
        ax.plot(r.record.t[:, 0], r.record.metrics["boundary_length"][:, 0], "k-")
        ax.set_title(f"{scenario}: length of C = c0", fontsize=9)
        ax.set_xlabel("t")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "boundary_length.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for r in results:
        if r.scenario != "split_merge_2d":
            continue
        m = r.record.metrics
        ax.plot(r.record.t[:, 0], m["worst_component_coverage"][:, 0], label=f"{r.law} ({r.topology}): worst loop's coverage")
    r0 = next(r for r in results if r.scenario == "split_merge_2d")
    ax.plot(r0.record.t[:, 0], r0.record.metrics["components"][:, 0] / 2, "k:", label="loops / 2")
    ax.set_xlabel("t")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "components.png"), dpi=110)
    plt.close(fig)


def _gif(result: Result, out: str, frames: int = 30, name: str | None = None) -> None:
    from swarm_env.render import Renderer, _pyplot, save_gif

    world = World(result.record.world.config)
    world.reset(seed=0)
    renderer, images = Renderer(world, size=(4.5, 3.2) if result.scenario == "gyre_2d" else (4.0, 3.0)), []
    rec = result.record
    for i in np.linspace(0, rec.t.shape[0] - 1, frames).astype(int):
        world.positions[:] = rec.positions[i]
        world.alive[:] = rec.alive[i]
        world.t[:] = rec.t[i]
        world._links = None
        world._sense()
        ax = renderer.draw(title=f"{result.scenario} ({result.law}, {result.topology})  t = {rec.t[i, 0]:.1f}")
        images.append(renderer.to_rgb(ax))
        _pyplot().close(ax.figure)
    save_gif(images, os.path.join(out, f"{name or result.scenario}.gif"), fps=8)


def beyond(out: str, steps: int | None = None, gifs: bool = True) -> tuple[list[Result], list[PaperResult]]:
    """Run :data:`RUNS` and :data:`PAPER_RUNS`, write the files of the module table into ``out``,
    return the results."""
    os.makedirs(out, exist_ok=True)
    results = [run(*spec, steps=steps) for spec in RUNS]
    paper = [run_paper(*spec, steps=steps) for spec in PAPER_RUNS]
    seeds = run_gyre_seeds(steps=steps)
    text = (
        "# Worlds past the paper\n\nWritten by `python -m baselines.beyond`.\n\n" + table(results) + "\n\n"
        f"## The gyre's laws on other blobs\n\n`random_gyre_2d`, one random blob per seed, seeds "
        f"{GYRE_SEEDS[0]}-{GYRE_SEEDS[-1]}, means over the seeds (the snake on its fixed ring).\n\n" + gyre_seeds_table(seeds) + "\n\n"
        "## The snake on sensed links on the paper's scenarios\n\n"
        "The tuned snake on its fixed ring of indices and on links re-formed every step from what each "
        "agent senses (topology `sensed`), same constants, seed 0, over all agents.\n\n" + paper_table(paper) + "\n"
    )
    with open(os.path.join(out, "results.md"), "w") as fh:
        fh.write(text)
    _plots(results, out)
    if gifs:
        for scenario in ("gyre_2d", "split_merge_2d"):
            _gif(next(r for r in results if r.scenario == scenario), out)
        scaled = [r for r in results if r.scenario == "gyre_2d" and r.law == "snake, lengths / 8" and r.topology == "ring"]
        if scaled:
            _gif(scaled[0], out, name="gyre_2d_snake")
        sensed = [r for r in results if r.scenario == "split_merge_2d" and r.topology == "sensed"]
        if sensed:
            _gif(sensed[0], out, name="split_merge_2d_sensed")
    return results, paper


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="baselines.beyond", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="docs/beyond", help="output directory (default: docs/beyond)")
    parser.add_argument("--quick", action="store_true", help="300 steps per run and no GIFs (a smoke test)")
    args = parser.parse_args(argv)
    results, paper = beyond(args.out, steps=300 if args.quick else None, gifs=not args.quick)
    print(table(results))
    print(paper_table(paper))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
