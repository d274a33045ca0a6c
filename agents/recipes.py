"""The training recipes of the shipped generalist policies: ``swarm-env train --recipe NAME``.

One command retrains a shipped model: ``swarm-env train --recipe generalist_2d --seed 0 --out
runs/generalist_2d/seed_0``. A recipe is the whole call of :func:`agents.train.train` as data;
``--seed``, ``--out``, ``--threads`` and ``--total-steps`` may be given beside it, nothing else
(the recipe is the record of what was trained).

| recipe | trains on | encoder | memory | budget (agent-steps) |
| --- | --- | --- | --- | --- |
| ``generalist_2d`` | the mixture ``generalist_2d`` of :mod:`agents.world_mix` | deepsets | a window of 4 steps (``history=4``) | 24 M |
| ``generalist_3d`` | the mixture ``generalist_3d``: the paper's sphere, moving and deforming spheres and its curve, in the ``world_padded`` frame | deepsets | none | 12 M |

Reward of both: the env's error, progress and collision terms with ``error_scale = 0.001``,
``w_error = 60``, ``alive_bonus = 0.5`` and a separation ramp from ``separation_distance = 0.1``
down to ``min_distance`` with ``w_collision = 10`` (ten times the error term's largest value per
step): the policy learns to keep its distance; no shield runs in training or evaluation.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

_REWARD = {"error_scale": 0.001, "w_error": 60, "separation_distance": 0.1, "w_collision": 10, "alive_bonus": 0.5}

RECIPES: dict[str, dict[str, Any]] = {
    "generalist_2d": {
        "scenario": "paper_2d_swarm",
        "train_mix": "generalist_2d",
        "total_steps": 16_000_000,
        "hyperparams": {"encoder": "deepsets", "batch_size": 7520},
        "env_kwargs": {"frame": "gradient_log", "action_scale": 12.0, "history": 4},
        "eval_every": 3_000_000,
        "eval_episodes": 2,
        "checkpoint_every": 6_000_000,
        "overrides": dict(_REWARD),
    },
    "generalist_3d": {
        "scenario": "paper_3d_surface",
        "train_mix": "generalist_3d",
        "total_steps": 12_000_000,
        "hyperparams": {"encoder": "deepsets", "net_arch": [128, 128]},
        "env_kwargs": {"frame": "local_padded", "action_scale": 12.0},
        "eval_every": 2_000_000,
        "eval_episodes": 2,
        "checkpoint_every": 4_000_000,
        "overrides": dict(_REWARD),
    },
}


def recipe(name: str) -> dict[str, Any]:
    """A copy of recipe ``name`` as keyword arguments of :func:`agents.train.train`, or
    ``ValueError`` naming the known recipes."""
    if name not in RECIPES:
        raise ValueError(f"unknown recipe {name!r}; expected one of {sorted(RECIPES)}")
    spec = {k: (dict(v) if isinstance(v, dict) else v) for k, v in RECIPES[name].items()}
    overrides = spec.pop("overrides")
    return {**spec, **overrides}


# ---------------------------------------------------------------------------- picking and shipping
def validation_score(run: str | Path) -> dict[str, Any]:
    """The best held-out (validation) evaluation of a run, ``best.json``: the row its shipped
    policy was saved at, with ``reward`` the selection score."""
    path = Path(run) / "best.json"
    if not path.is_file():
        raise FileNotFoundError(f"no best.json in {run}: has the run finished an evaluation?")
    return json.loads(path.read_text())


def pick(runs: list[str]) -> str:
    """The run whose best validation score (``reward`` of ``best.json``) is highest: the shipped
    model is chosen on the runs' validation seeds, never on the benchmark's."""
    return max(runs, key=lambda r: float(validation_score(r)["reward"]))


def ship(run: str | Path, name: str) -> Path:
    """Copy the run's policy (``policy.json``, ``policy.safetensors``) and ``config.json`` into
    ``agents/pretrained/<name>`` (the package data ``pretrained:<name>`` loads)."""
    from agents.pretrained import ROOT

    dest = ROOT / name
    dest.mkdir(exist_ok=True)
    for file in ("policy.json", "policy.safetensors", "config.json"):
        shutil.copyfile(Path(run) / file, dest / file)
    return dest


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.recipes --runs A,B,C [--ship NAME]``: each run's validation score, the
    pick, and (with ``--ship``) the pick copied into the package."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m agents.recipes", description="Pick a recipe's model on validation.")
    p.add_argument("--runs", required=True, help="comma-separated run directories of one recipe (its seeds)")
    p.add_argument("--ship", default=None, metavar="NAME", help="copy the pick into agents/pretrained/NAME")
    args = p.parse_args(argv)
    runs = args.runs.split(",")
    try:
        rows = {r: validation_score(r) for r in runs}
    except FileNotFoundError as exc:
        p.error(str(exc))
    print("| run | steps | validation reward | mean error | collisions from step 5 |")
    print("| --- | --- | --- | --- | --- |")
    for r, row in rows.items():
        print(f"| {r} | {int(float(row['steps'])):,} | {float(row['reward']):.4f} | {100 * float(row['mean_error']):.2f}% "
              f"| {float(row['collisions_after_5']):.1f} |")
    best = pick(runs)
    print(f"picked {best}")
    if args.ship:
        print(f"shipped to {ship(best, args.ship)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
