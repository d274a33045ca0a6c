"""The training recipes of the shipped generalist policies: ``swarm-env train --recipe NAME``.

One command retrains a shipped model: ``swarm-env train --recipe generalist_2d_stage2 --seed 0 --out
runs/generalist_2d_stage2/seed_0``. A recipe is the whole call of :func:`agents.train.train` as data;
``--seed``, ``--out``, ``--threads``, ``--total-steps`` and ``--warm-start`` may be given beside
it, nothing else (the recipe is the record of what was trained).

<recipes table>

The common reward: the env's error, progress and collision terms with ``error_scale = 0.001``,
``w_error = 60``, ``alive_bonus = 0.5`` and a separation ramp from ``separation_distance = 0.1``
down to ``min_distance`` with ``w_collision = 10`` (a step closer than ``min_distance`` costs 10;
the error term costs at most 0.41 a step, at 100% error): the policy learns to keep its
distance; no shield runs in training or evaluation.

``generalist_2d_imitation`` and the shipped ``generalist_3d`` are not trained here: they are
``generalist_2d_stage2`` and ``generalist_3d_stage1`` fitted to scripted teachers
(:mod:`agents.imitation`; their calls are :data:`IMITATION_RECIPES`). The shipped
``generalist_2d`` is ``generalist_2d_imitation`` trained on by anchored PPO
(:mod:`agents.anchored`): its recipe is here, and so is that of ``generalist_2d_anchor10``, the
same with a tighter anchor and lag drawn more often, which it replaced.

A recipe that starts from another shipped model (``generalist_2d_stage2`` from ``generalist_2d_stage1``,
which starts from ``generalist_2d_base``; ``generalist_3d_stage1`` from ``generalist_3d_base``) is two or
three commands from scratch: the base's recipe, then each next one with ``--warm-start`` naming the
final model of the one before, e.g. ``swarm-env train --recipe generalist_3d_stage1 --warm-start
ppo:runs/generalist_3d_base/seed_1@last``.

On the gyres that ramp leaves no room on the boundary: its level set is 1.6-1.8 long for most of
an episode, 0.063-0.070 of it per agent at N = 25, so an agent on it pays 6-7.4 a step, 24-30
times what the error term gains from 67% to 1% error (``python -m agents.spacing``). A ramp from
0.06 instead halved the gyres' error, but collided 1.1 to 23 times an episode on 10 of the 11
benchmark tasks where this one collides at most once (and 195-311 times on the gyres), so it was
not shipped (:doc:`/guides/generalist`).
"""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

_REWARD = {"error_scale": 0.001, "w_error": 60, "separation_distance": 0.1, "w_collision": 10, "alive_bonus": 0.5}

_BASE_2D: dict[str, Any] = {
    "scenario": "paper_2d_swarm",
    "train_mix": "generalist_2d",
    "total_steps": 16_000_000,
    "hyperparams": {"encoder": "deepsets", "batch_size": 7520, "learning_rate": 3e-4},
    "env_kwargs": {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 4},
    "eval_every": 3_000_000,
    "eval_episodes": 2,
    "checkpoint_every": 6_000_000,
    "overrides": dict(_REWARD),
}
_BASE_3D: dict[str, Any] = {
    "scenario": "paper_3d_surface",
    "train_mix": "generalist_3d",
    "total_steps": 8_000_000,
    "hyperparams": {"encoder": "deepsets", "net_arch": [128, 128], "learning_rate": 3e-4},
    "env_kwargs": {"frame": "local_padded", "action_scale": 12.0},
    "eval_every": 2_000_000,
    "eval_episodes": 2,
    "checkpoint_every": 4_000_000,
    "overrides": dict(_REWARD),
}


# the base trained on with its N = 100 slot's paper worlds on 1000-step episodes and three times the
# separation ramp's weight (guides/generalist.md, "Warm starts"); shipped as generalist_2d until the
# second stage took the name and these weights were renamed generalist_2d_stage1 (the SHA-256 is the same)
_STAGE1: dict[str, Any] = {**_BASE_2D, "train_mix": "generalist_2d_long100", "warm_start": "pretrained:generalist_2d_base",
                           "total_steps": 4_000_000, "hyperparams": {**_BASE_2D["hyperparams"], "learning_rate": 1e-4},
                           "eval_every": 2_000_000, "checkpoint_every": 2_000_000, "overrides": {**_REWARD, "w_collision": 30}}
#: each warm-started recipe is its base with what it changes written over it
RECIPES: dict[str, dict[str, Any]] = {
    "generalist_2d_base": _BASE_2D,
    "generalist_2d_stage1": _STAGE1,
    # the first stage trained on once more, with the gyres' wide error term at half the pull and three
    # times its collision weight there (guides/generalist.md, "Second stages"); shipped as generalist_2d
    # until the imitation stage (agents.imitation) took the name on 2026-12-24
    "generalist_2d_stage2": {**_STAGE1, "train_mix": "generalist_2d_gyre_wide_spaced", "warm_start": "pretrained:generalist_2d_stage1"},
    # the imitation stage trained on by PPO anchored to itself (agents.anchored, W = 3 after a critic
    # warm-up of 500,000 agent-steps) on the second stage's mixture, with w_collision 90 everywhere
    # (guides/generalist.md, "The looser anchor ships")
    "generalist_2d": {**_STAGE1, "train_mix": "generalist_2d_gyre_wide_spaced", "warm_start": "pretrained:generalist_2d_imitation",
                      "total_steps": 12_000_000,
                      "hyperparams": {**_STAGE1["hyperparams"], "link_order": True, "anchor_weight": 3.0, "critic_warmup": 500_000},
                      "overrides": {**_STAGE1["overrides"], "w_collision": 90}},
    # as generalist_2d with W = 10 and the actuator lag drawn 4 fault draws of 9 (guides/generalist.md,
    # "The anchored stage ships"); shipped as generalist_2d until the looser anchor took the name on 2026-12-25
    "generalist_2d_anchor10": {**_STAGE1, "train_mix": "generalist_2d_lag_heavy", "warm_start": "pretrained:generalist_2d_imitation",
                               "total_steps": 12_000_000,
                               "hyperparams": {**_STAGE1["hyperparams"], "link_order": True, "anchor_weight": 10.0,
                                               "critic_warmup": 500_000},
                               "overrides": {**_STAGE1["overrides"], "w_collision": 90}},
    "generalist_3d_base": _BASE_3D,
    # the base trained on with twice the pay for a tight hold: from scratch that reward held the
    # spheres tighter and lost the curve; from the base it holds both tighter (guides/generalist.md)
    # shipped as generalist_3d until the imitation stage (agents.imitation) took the name on 2026-12-24
    "generalist_3d_stage1": {**_BASE_3D, "warm_start": "pretrained:generalist_3d_base",
                      "total_steps": 3_000_000, "hyperparams": {**_BASE_3D["hyperparams"], "learning_rate": 1e-4},
                      "eval_every": 1_000_000, "checkpoint_every": 3_000_000,
                      "overrides": {**_REWARD, "w_error": 120, "alive_bonus": 1.0}},
}


def _anchor_cell(hyperparams: Mapping[str, Any]) -> str:
    """The recipes table's anchor cell: ``W, warm-up`` for an anchored recipe, ``-`` for plain PPO."""
    if not hyperparams.get("anchor_weight"):
        return "-"
    return f"{hyperparams['anchor_weight']:g}, {hyperparams.get('critic_warmup', 0):,} agent-steps"


if __doc__:  # the module table is made from RECIPES, the one record of them (python -OO strips docstrings)
    __doc__ = __doc__.replace("<recipes table>", "\n".join(
        ["| recipe | starts from (:mod:`agents.warm_start`) | trains on (:mod:`agents.world_mix`) | frame "
         "| action (``action_scale``, ``action_power``) | encoder | memory (``history``) | reward beyond the common one "
         "| learning rate (decaying linearly to 0) | anchor (:mod:`agents.anchored`: weight, critic warm-up) | agent-steps |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        + [f"| ``{name}`` | {'``' + r['warm_start'] + '``' if r.get('warm_start') else 'a random draw'} "
           f"| mixture ``{r['train_mix']}`` | ``{r['env_kwargs']['frame']}`` "
           f"| {r['env_kwargs']['action_scale']:g}, {r['env_kwargs'].get('action_power', 1.0):g} | {r['hyperparams']['encoder']} "
           f"| {r['env_kwargs'].get('history', 0)} steps "
           f"| {', '.join(f'``{k} = {v:g}``' for k, v in r['overrides'].items() if _REWARD.get(k) != v) or '-'} "
           f"| {r['hyperparams']['learning_rate']:g} "
           f"| {_anchor_cell(r['hyperparams'])} | {r['total_steps'] / 1e6:g} M |" for name, r in RECIPES.items()]
    ))


#: The shipped models made by imitation rather than trained: keyword arguments of
#: :func:`agents.imitation.distil` (``python -m agents.imitation --recipe NAME``).
IMITATION_RECIPES: dict[str, dict[str, Any]] = {
    # generalist_2d_stage2, its link slots labelled, fitted to the shielded laws, five rounds of DAgger, the
    # samples near a neighbour weighed 4 times and the snake's first 15 steps taught by the start behind the
    # shield (guides/generalist.md, "Imitation", "Labelled links" and "Near a neighbour"); shipped as
    # generalist_2d until the anchored stage took the name on 2026-12-25
    "generalist_2d_imitation": {"start": "pretrained:generalist_2d_stage2", "mixture": "generalist_2d_long100",
                                "rounds": 5, "steps": 4000, "epochs": 3, "learning_rate": 1e-3, "link_order": True,
                                "near_weight": 4.0, "approach": 15},
    # generalist_3d_stage1 fitted to its own start on the spheres and the shielded gradient law on the curve
    "generalist_3d": {"start": "pretrained:generalist_3d_stage1", "mixture": "generalist_3d_curve",
                      "rounds": 5, "steps": 4000, "epochs": 3, "learning_rate": 1e-3},
}


def recipe(name: str) -> dict[str, Any]:
    """A copy of recipe ``name`` as keyword arguments of :func:`agents.train.train`, or
    ``ValueError`` naming the known recipes."""
    if name not in RECIPES:
        if name in IMITATION_RECIPES:
            raise ValueError(f"{name!r} is made by imitation, not trained by a recipe: python -m agents.imitation "
                             f"--recipe {name} --seed 0 --out runs/{name}/seed_0; the training recipes are {sorted(RECIPES)}")
        raise ValueError(f"unknown recipe {name!r}; expected one of {sorted(RECIPES)}")
    spec = {k: (dict(v) if isinstance(v, dict) else v) for k, v in RECIPES[name].items()}
    overrides = spec.pop("overrides")
    return {**spec, **overrides}


# ---------------------------------------------------------------------------- picking and shipping
#: the issue's bound on safety: at most this many collisions an episode from step 5
SAFE_COLLISIONS = 1.0
#: episodes per validation world when the pick measures a run's final model (:func:`validate`)
PICK_EPISODES = 8


def world_collisions(row: Mapping[str, float]) -> dict[str, float]:
    """Each validation world's collisions an episode from step 5 in ``row``, by world label (the
    ``<label>/collisions_after_5`` keys :func:`agents.world_mix.evaluate_mixture` writes)."""
    suffix = "/collisions_after_5"
    return {k.removesuffix(suffix): float(v) for k, v in row.items() if k.endswith(suffix)}


def safe_worlds(row: Mapping[str, float]) -> int:
    """How many validation worlds of ``row`` (:func:`world_collisions`) have at most
    :data:`SAFE_COLLISIONS` collisions an episode from step 5: the issue's target, reported
    beside the pick."""
    return sum(v <= SAFE_COLLISIONS for v in world_collisions(row).values())


def collision_score(row: Mapping[str, float]) -> float:
    """``mean(log10(1 + collisions))`` over the validation worlds of ``row``, with each world's
    collisions an episode from step 5: 0 when no world collides, 1 when each collides 9 times.
    On the log scale of :func:`agents.world_mix.log_error_score`, and smooth: a count of the
    worlds under one collision flips on a fraction of a collision, which 8 episodes do not
    measure (:func:`pick`)."""
    counts = np.asarray(list(world_collisions(row).values()), dtype=float)
    return float(np.mean(np.log10(1.0 + counts)))


def pick_score(row: Mapping[str, float]) -> float:
    """The figure :func:`pick` maximises: ``log_error_score - collision_score``. Error and
    collisions weigh alike on the log scale: every world's error ten times smaller is worth
    every world's collisions going from 9 an episode to none."""
    return float(row["log_error_score"]) - collision_score(row)


def with_pick_scores(row: dict[str, float]) -> dict[str, float]:
    """``row`` (of :func:`agents.world_mix.evaluate_mixture`) with ``safe_worlds``,
    ``collision_score`` and ``pick_score`` added (the functions of those names); returns it."""
    row["safe_worlds"] = float(safe_worlds(row))
    row["collision_score"] = collision_score(row)
    row["pick_score"] = pick_score(row)
    return row


def _validation_setup(run: str | Path, episodes: int, mixture: str | None,
                      eval_seed: int | None) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(protocol, config)`` of a validation of ``run``: what :func:`validate` keeps beside the row
    (the mixture, the episode count, the seed when it is not the run's, the worlds), and the run's
    config with them written over it, for :func:`agents.world_mix.evaluate_mixture`."""
    import json

    from agents.runs import run_config
    from agents.world_mix import get_mixture

    config = run_config(run)
    if not (mixture or config.get("train_mix")):
        raise ValueError(f"{run} was not trained on a mixture of worlds: name the mixture to validate on")
    mix = get_mixture(mixture or config["train_mix"])
    seed = {} if eval_seed is None else {"eval_seed": int(eval_seed)}
    worlds = [[label, scenario, dict(overrides)] for label, scenario, overrides in mix.validation]
    protocol = json.loads(json.dumps({"mixture": mix.name, "episodes": int(episodes), **seed, "worlds": worlds}))
    return protocol, {**config, "train_mix": mix.name, "eval_episodes": int(episodes), **seed}


def _measured(run: str | Path, config: Mapping[str, Any], which: str) -> dict[str, float]:
    """The row of the policy of ``run`` (``which``: ``"last"`` or ``"best"``) on ``config``'s
    validation worlds, with :func:`with_pick_scores`."""
    from agents.policies import load_policy
    from agents.world_mix import evaluate_mixture
    from swarm_env.world import World

    def policy_for(world_config: Any) -> Any:
        return load_policy(run, World(world_config, 1).layout, which=which)

    return with_pick_scores(evaluate_mixture(policy_for, config))


def measure(run: str | Path, episodes: int = PICK_EPISODES, mixture: str | None = None, eval_seed: int | None = None,
            which: str = "last") -> tuple[dict[str, Any], dict[str, float]]:
    """``(protocol, row)`` as :func:`validate` measures them, on other episodes when ``eval_seed``
    is given (the protocol then records it), and for ``which="best"`` the folder's ``policy.json``
    (a package model's, which has no ``last/``). Nothing is written: a run's
    ``pick_validation.json`` stays the pick's record."""
    protocol, config = _validation_setup(run, episodes, mixture, eval_seed)
    return protocol, _measured(run, config, which)


def validate(run: str | Path, episodes: int = PICK_EPISODES, mixture: str | None = None,
             eval_seed: int | None = None) -> dict[str, float]:
    """The run's final model (``last/``, what :func:`ship` copies) measured on the validation
    worlds of ``mixture`` (default the run's own), ``episodes`` episodes each on the run's
    evaluation seeds, or from ``eval_seed`` when given (never the benchmark's): the row of
    :func:`agents.world_mix.evaluate_mixture`, with ``safe_worlds``, ``collision_score`` and
    ``pick_score`` (the functions of those names). Kept in ``RUN/pick_validation.json`` with the
    protocol it was measured under, and measured again when the protocol differs (another mixture,
    other worlds, another episode count or another ``eval_seed``)."""
    import json

    protocol, config = _validation_setup(run, episodes, mixture, eval_seed)
    cache = Path(run) / "pick_validation.json"
    if cache.is_file():
        saved = json.loads(cache.read_text())
        if saved.get("protocol") == protocol:
            return saved["row"]
    row = _measured(run, config, "last")
    cache.write_text(json.dumps({"protocol": protocol, "row": row}, indent=1))
    return row


def pick(runs: list[str], episodes: int = PICK_EPISODES, mixture: str | None = None,
         eval_seed: int | None = None) -> str:
    """The run whose final model has the highest :func:`pick_score` on the validation worlds
    (:func:`validate`): its error and its collisions, on one log scale, for the policy must be
    safe by itself. The shipped model is chosen on the runs' validation seeds, never on the
    benchmark's. A recipe ships the model its run ended with (the learning rate has decayed to
    0 by then).

    Each run is measured on its own evaluation seed unless ``eval_seed`` is given. A run of
    :mod:`agents.train` evaluates from its seed plus 1 000 000, so without ``eval_seed`` the seeds
    of one recipe are compared on different episodes; with it they are compared on the same ones
    (the imitation runs inherit their start's seed, so theirs always were).

    Until 2026-12-23 the pick was the error score alone, read from the last row of each run's
    ``evaluations.csv`` (two episodes of ten worlds); it picked the seed of the wide error term
    that collided most. Ranking first by :func:`safe_worlds` was tried and dropped: two models
    with 9 safe worlds of 15 on validation (the shipped one and seed 2 of the wide error term)
    were 8 and 4 of the 10 ``swarm`` and ``faults`` tasks on the benchmark, and the one the
    count preferred by its error collided 3 times as often on validation (:doc:`/guides/generalist`)."""
    return _best({r: validate(r, episodes, mixture, eval_seed) for r in runs})


def _best(rows: Mapping[str, Mapping[str, float]]) -> str:
    """The run of ``rows`` (run -> :func:`validate` row) with the highest :func:`pick_score`."""
    return max(rows, key=lambda r: pick_score(rows[r]))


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


def validation_table(rows: Mapping[str, Mapping[str, float]]) -> str:
    """The Markdown table ``python -m agents.recipes`` prints: one line per run of ``rows`` (run ->
    :func:`validate` row), its scores, safe worlds, mean error and collisions, and the worlds over
    :data:`SAFE_COLLISIONS`."""
    worlds = sorted(world_collisions(next(iter(rows.values()))))
    lines = [f"| run | pick score | log-error score | collision score | worlds with at most {SAFE_COLLISIONS:g} collision an episode "
             f"(of {len(worlds)}) | mean error (mean over worlds) | collisions from step 5 (mean over worlds) | worlds over |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r, row in rows.items():
        collisions = world_collisions(row)
        over = ", ".join(f"{w} {collisions[w]:.1f}" for w in worlds if collisions[w] > SAFE_COLLISIONS)
        lines.append(f"| {r} | {pick_score(row):.3f} | {row['log_error_score']:.3f} | {collision_score(row):.3f} "
                     f"| {safe_worlds(row)} | {100 * row['mean_error']:.2f}% | {row['collisions_after_5']:.1f} | {over or '-'} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """``python -m agents.recipes --runs A,B,C [--episodes K] [--validation MIXTURE] [--eval-seed S] [--threads T]
    [--ship NAME]``: each run's final model on the validation worlds (:func:`validate`; with
    ``--eval-seed``, every run on the same episodes from seed ``S``), the pick (:func:`pick`), and
    (with ``--ship``) the pick copied into the package."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m agents.recipes", description="Pick a recipe's model on validation.")
    p.add_argument("--runs", required=True, help="comma-separated run directories of one recipe (its seeds)")
    p.add_argument("--episodes", type=int, default=PICK_EPISODES, help=f"episodes per validation world (default {PICK_EPISODES})")
    p.add_argument("--validation", default=None, metavar="MIXTURE",
                   help="measure on this mixture's validation worlds (default: each run's own mixture)")
    p.add_argument("--eval-seed", type=int, default=None, metavar="S",
                   help="measure every run on the episodes from seed S (default: each run's own evaluation seed)")
    p.add_argument("--ship", default=None, metavar="NAME", help="copy the pick into agents/pretrained/NAME")
    p.add_argument("--threads", type=int, default=1, help="torch and numba threads (default 1, the fastest on a shared machine)")
    args = p.parse_args(argv)
    if args.threads < 1:
        p.error(f"--threads must be a positive number of threads, got {args.threads}")
    from agents.runs import set_threads

    set_threads(args.threads)
    if args.episodes < 1:
        p.error(f"--episodes must be a positive number of episodes, got {args.episodes}")
    if args.eval_seed is not None and args.eval_seed < 0:
        p.error(f"--eval-seed must be a non-negative seed, got {args.eval_seed}")
    runs = args.runs.split(",")
    missing = [r for r in runs if not all((Path(r) / f).is_file() for f in ("config.json", "last/policy.json"))]
    if missing:
        p.error(f"no config.json and final model (last/policy.json) in {', '.join(missing)}: has the run finished?")
    try:
        rows = {r: validate(r, args.episodes, args.validation, args.eval_seed) for r in runs}
    except ValueError as exc:
        p.error(str(exc))
    print(validation_table(rows))
    best = _best(rows)  # pick(), on the rows measured above
    print(f"picked {best}")
    if args.ship:
        print(f"shipped to {ship(best, args.ship)}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
