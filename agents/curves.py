"""Learning curves of several runs on one plot: ``python -m agents.curves``.

``python -m agents.curves --runs docs/rl/ppo_deepsets,docs/rl/mappo_deepsets --labels IPPO,MAPPO
--out docs/rl/mappo_vs_ippo.png`` reads each run's ``evaluations.csv`` (the held-out evaluations
of :mod:`agents.train`) and draws, against agent-steps, the mean relative error, the tracking
error, the speed along the boundary and the collisions per episode from step 5 (all collisions for
runs older than that count), one line per run.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

PANELS = (
    ("mean_error", "mean relative error", True),
    ("tracking_error", "tracking error (2nd half)", True),
    ("speed_along", "speed along the boundary", False),
    ("collisions_after_5", "collisions from step 5 / episode", False),
)
#: runs written before ``collisions_after_5`` existed draw this panel from the older count
FALLBACK = {"collisions_after_5": ("collisions", "collisions / episode")}


def plot_curves(runs: list[str], labels: list[str], out: str, title: str | None = None) -> str:
    """Write the figure (module docstring) to ``out``; returns ``out``."""
    from swarm_env.render import _pyplot

    if len(labels) != len(runs):
        raise ValueError(f"{len(runs)} runs but {len(labels)} labels: give one label per run")
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(PANELS), figsize=(3.2 * len(PANELS), 3.0), dpi=100)
    for run, label in zip(runs, labels):
        path = Path(run) / "evaluations.csv"
        if not path.is_file():
            raise FileNotFoundError(f"no evaluations.csv in {run}: is it a training output directory?")
        rows = list(csv.DictReader(open(path)))
        steps = [float(r["steps"]) for r in rows]
        for ax, (key, name, log) in zip(axes, PANELS):
            if key not in rows[0] and key in FALLBACK:
                key, name = FALLBACK[key]
            ax.plot(steps, [float(r[key]) for r in rows], marker=".", label=label)
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("agent-steps", fontsize=8)
            if log:
                ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m agents.curves", description=__doc__.splitlines()[0])
    p.add_argument("--runs", required=True, help="comma-separated training output directories")
    p.add_argument("--labels", default=None, help="comma-separated, one per run (default the directory names)")
    p.add_argument("--title", default=None)
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    runs = args.runs.split(",")
    labels = args.labels.split(",") if args.labels else [Path(r).name for r in runs]
    try:
        print(plot_curves(runs, labels, args.out, args.title))
    except (ValueError, FileNotFoundError) as exc:
        p.error(str(exc))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
