"""The training recipes of the shipped generalist policies: ``swarm-env train --recipe NAME``.

One command retrains a shipped model: ``swarm-env train --recipe generalist_2d --seed 0 --out
runs/generalist_2d/seed_0``. A recipe is the whole call of :func:`agents.train.train` as data;
``--seed``, ``--out``, ``--threads`` and ``--total-steps`` may be given beside it, nothing else
(the recipe is the record of what was trained).

<recipes table>

Reward of both: the env's error, progress and collision terms with ``error_scale = 0.001``,
``w_error = 60``, ``alive_bonus = 0.5`` and a separation ramp from ``separation_distance = 0.1``
down to ``min_distance`` with ``w_collision = 10`` (a step closer than ``min_distance`` costs 10;
the error term costs at most 0.41 a step, at 100% error): the policy learns to keep its
distance; no shield runs in training or evaluation.

On the gyres that ramp leaves no room on the boundary: its level set is 1.6-1.8 long for most of
an episode, 0.063-0.070 of it per agent at N = 25, so an agent on it pays 6-7.4 a step, 24-30
times what the error term gains from 67% to 1% error (``python -m agents.spacing``). A ramp from
0.06 instead halved the gyres' error, but collided 1.1 to 23 times an episode on 10 of the 11
benchmark tasks where this one collides at most once (and 195-311 times on the gyres), so it was
not shipped (:doc:`/guides/generalist`).
"""

from __future__ import annotations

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
        "env_kwargs": {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 4},
        "eval_every": 3_000_000,
        "eval_episodes": 2,
        "checkpoint_every": 6_000_000,
        "overrides": dict(_REWARD),
    },
    "generalist_3d": {
        "scenario": "paper_3d_surface",
        "train_mix": "generalist_3d",
        "total_steps": 8_000_000,
        "hyperparams": {"encoder": "deepsets", "net_arch": [128, 128]},
        "env_kwargs": {"frame": "local_padded", "action_scale": 12.0},
        "eval_every": 2_000_000,
        "eval_episodes": 2,
        "checkpoint_every": 4_000_000,
        "overrides": dict(_REWARD),
    },
}


if __doc__:  # the module table is made from RECIPES, the one record of them (python -OO strips docstrings)
    __doc__ = __doc__.replace("<recipes table>", "\n".join(
        ["| recipe | trains on (:mod:`agents.world_mix`) | frame | action (``action_scale``, ``action_power``) | encoder "
         "| memory (``history``) | agent-steps |",
         "| --- | --- | --- | --- | --- | --- | --- |"]
        + [f"| ``{name}`` | mixture ``{r['train_mix']}`` | ``{r['env_kwargs']['frame']}`` "
           f"| {r['env_kwargs']['action_scale']:g}, {r['env_kwargs'].get('action_power', 1.0):g} | {r['hyperparams']['encoder']} "
           f"| {r['env_kwargs'].get('history', 0)} steps | {r['total_steps'] / 1e6:g} M |" for name, r in RECIPES.items()]
    ))


def recipe(name: str) -> dict[str, Any]:
    """A copy of recipe ``name`` as keyword arguments of :func:`agents.train.train`, or
    ``ValueError`` naming the known recipes."""
    if name not in RECIPES:
        raise ValueError(f"unknown recipe {name!r}; expected one of {sorted(RECIPES)}")
    spec = {k: (dict(v) if isinstance(v, dict) else v) for k, v in RECIPES[name].items()}
    overrides = spec.pop("overrides")
    return {**spec, **overrides}


# ---------------------------------------------------------------------------- picking and shipping
def final_validation(run: str | Path) -> dict[str, float]:
    """The last held-out (validation) evaluation of a run, from its ``evaluations.csv``: the
    figures of the model the run ended with, and its ``log_error_score``
    (:func:`agents.world_mix.log_error_score` over the validation worlds' mean errors)."""
    import csv

    from agents.world_mix import log_error_score

    path = Path(run) / "evaluations.csv"
    if not path.is_file():
        raise FileNotFoundError(f"no evaluations.csv in {run}: has the run finished an evaluation?")
    row = {k: float(v) for k, v in list(csv.DictReader(open(path)))[-1].items() if v not in ("", None)}
    row["log_error_score"] = log_error_score([v for k, v in row.items() if k.endswith("/mean_error")])
    return row


def pick(runs: list[str]) -> str:
    """The run whose final model scores best on the validation worlds (``log_error_score`` of
    :func:`final_validation`): the shipped model is chosen on the runs' validation seeds, never on
    the benchmark's. A recipe ships the model its run ended with (the learning rate has decayed
    to 0 by then), the one :func:`final_validation` measured."""
    return max(runs, key=lambda r: final_validation(r)["log_error_score"])


def ship(run: str | Path, name: str) -> Path:
    """Copy the run's last policy (``last/policy.json``, ``last/policy.safetensors``) and its
    ``config.json`` into ``agents/pretrained/<name>`` (the package data ``pretrained:<name>`` loads)."""
    from agents.pretrained import ROOT

    dest = ROOT / name
    dest.mkdir(exist_ok=True)
    for file in ("policy.json", "policy.safetensors"):
        shutil.copyfile(Path(run) / "last" / file, dest / file)
    shutil.copyfile(Path(run) / "config.json", dest / "config.json")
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
        rows = {r: final_validation(r) for r in runs}
    except FileNotFoundError as exc:
        p.error(str(exc))
    print("| run | agent-steps | validation log-error score | mean error (mean over worlds) | collisions from step 5 (mean over worlds) |")
    print("| --- | --- | --- | --- | --- |")
    for r, row in rows.items():
        print(f"| {r} | {int(row['steps']):,} | {row['log_error_score']:.3f} | {100 * row['mean_error']:.2f}% "
              f"| {row['collisions_after_5']:.1f} |")
    best = pick(runs)
    print(f"picked {best}")
    if args.ship:
        print(f"shipped to {ship(best, args.ship)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
