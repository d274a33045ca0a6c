"""Training over a mixture of worlds: :class:`WorldMixVecEnv` (``swarm-env train --train-mix NAME``).

A generalist policy is trained on many worlds at once. The vec env holds a fixed list of world
slots; slot ``m`` always has ``sizes[m]`` agents, so the SB3 batch keeps its shape, and at every
reset of a slot (the first, and each end of episode) a world is drawn for it:

1. a :class:`Draw` among those of the mixture that run with ``sizes[m]`` agents, with probability
   proportional to its ``weight``;
2. a fault kind drawn uniformly from the mixture's ``faults`` (the kinds of
   :mod:`agents.fault_mix`, with intensities of ``paper_2d_swarm_<kind>`` scaled by a factor
   drawn in ``[0.5, 1.5]``), laid over the drawn world.

The mixtures are data (:data:`MIXTURES`); ``swarm-env train --train-mix list`` prints them.

| mixture | slot sizes | worlds (weight) | faults |
| --- | --- | --- | --- |
| ``generalist_2d`` | 10, 25, 25, 25, 50, 100 | see :data:`GENERALIST_2D` | clean (x2), noisy, failures, lossy, lag |
| ``generalist_2d_long100`` | as ``generalist_2d`` | as ``generalist_2d``, the N = 100 slot's paper worlds on 1000-step episodes (:func:`long_episodes`) | as ``generalist_2d`` |
| ``generalist_2d_wide`` | 10, 10, 25 (x6), 50, 100 | as ``generalist_2d_long100`` | as ``generalist_2d`` |
| ``generalist_2d_gyre_room`` | as ``generalist_2d`` | as ``generalist_2d_long100``, the two gyres with ``separation_distance = 0.06`` (:func:`with_draw_overrides`) | as ``generalist_2d`` |
| ``generalist_2d_gyre_heavy`` | as ``generalist_2d`` | as ``generalist_2d_long100``, the two gyres at weight 6 instead of 1.5 | as ``generalist_2d`` |
| ``generalist_2d_gyre_wide`` | as ``generalist_2d`` | as ``generalist_2d_long100``, the two gyres with ``error_scale = 0.1``, ``w_error = 10``, ``alive_bonus = 3`` | as ``generalist_2d`` |
| ``generalist_2d_gyre_wide_half`` | as ``generalist_2d`` | as ``generalist_2d_gyre_wide``, with ``w_error = 5`` and ``alive_bonus = 1.5`` on the gyres | as ``generalist_2d`` |
| ``generalist_2d_gyre_wide_room`` | as ``generalist_2d`` | as ``generalist_2d_gyre_wide_half``, with ``separation_distance = 0.06`` on the gyres | as ``generalist_2d`` |
| ``generalist_2d_gyre_wide_spaced`` | as ``generalist_2d`` | as ``generalist_2d_gyre_wide_half``, with ``w_collision = 90`` on the gyres | as ``generalist_2d`` |
| ``generalist_2d_lag_heavy`` | as ``generalist_2d`` | as ``generalist_2d_gyre_wide_spaced`` | clean (x2), noisy, failures, lossy, lag (x4) |
| ``generalist_2d_approach`` | as ``generalist_2d`` | as ``generalist_2d_lag_heavy``, with a 100-step twin of each draw that does not set its own length (:func:`approach_twins`) | as ``generalist_2d_lag_heavy`` |
| ``generalist_3d`` | 125, 125, 14, 14 | the paper's sphere, moving sphere and deforming sphere (125), its curve (14) | clean |
| ``generalist_3d_curve`` | 125, 125, 14 (x6) | as ``generalist_3d`` | clean |
| ``generalist_3d_curve_spheres`` | 125 (x3), 14 (x6) | as ``generalist_3d`` | clean |
| ``generalist_3d_curve_paid`` | as ``generalist_3d_curve`` | as ``generalist_3d``, the curve with ``w_error = 240`` and ``alive_bonus = 2`` | clean |

The layouts of every draw must agree (a policy has one input size); the constructor checks it
and names the world whose layout differs. A ring start is widened with the swarm size
(``start_radius * max(1, N / 25)``, the spacing of the benchmark's ``swarm`` tasks).

Held-out evaluation during training (the best-checkpoint rule of :mod:`agents.train`) runs on
the mixture's ``validation`` worlds, one after another, on the run's evaluation seeds (never the
benchmark's): :func:`evaluate_mixture`. The pick among a recipe's seeds
(:func:`agents.recipes.pick`) measures each seed's final model on them again, with more
episodes. ``generalist_2d`` validates on every 2D task of the benchmark's ``swarm``, ``faults``
and ``beyond`` suites but the two that observe the flow, with the task's overrides
(:func:`benchmark_worlds`); until 2026-12-23 it validated on ten of them (``swarm_n25``,
``swarm_n100``, ``moving_a015``, ``fault_lag``, ``fault_failures``, ``random_field``,
``ellipse``, the two gyres and ``split_merge``; the same starts, as the evaluation overrides set
``start_jitter`` 0.05).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from agents.fault_mix import check_fault_kinds, fault_overrides
from agents.mix_env import MixVecEnv
from swarm_env.vector import BoundaryVecEnv

#: the swarm size the scenarios' ring starts are drawn for (the benchmark's ``swarm`` tasks widen
#: the ring in proportion beyond it)
RING_SIZE = 25


@dataclass(frozen=True)
class Draw:
    """One world a mixture may draw: ``scenario`` with ``overrides`` (on top of the run's world
    overrides), for the swarm sizes ``sizes`` (``None``: any), drawn with weight ``weight``."""

    label: str
    scenario: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    sizes: tuple[int, ...] | None = None
    weight: float = 1.0


@dataclass(frozen=True)
class Mixture:
    """A named training mixture: the slot sizes, the worlds, the fault kinds laid over them and
    the validation worlds (``(label, scenario, overrides)``) the best checkpoint is chosen on."""

    name: str
    sizes: tuple[int, ...]
    draws: tuple[Draw, ...]
    faults: tuple[str, ...]
    validation: tuple[tuple[str, str, Mapping[str, Any]], ...]
    fault_source: str = "paper_2d_swarm"

    def draws_for(self, n_agents: int) -> list[Draw]:
        return [d for d in self.draws if d.sizes is None or n_agents in d.sizes]


def benchmark_worlds(suites: Sequence[str], skip: Sequence[str] = ()) -> list[tuple[str, str, dict[str, Any]]]:
    """The tasks of the benchmark's ``suites`` as validation worlds ``(name, scenario,
    overrides)`` (:mod:`agents.benchmark.tasks`; the seeds are the run's, never the task's),
    leaving out the tasks with an override in ``skip``."""
    from agents.benchmark.tasks import suite_tasks

    return [(t.name, t.scenario, dict(t.overrides)) for s in suites for t in suite_tasks(s) if not set(skip) & set(t.overrides)]


_ANY = (10, 25, 50, 100)
_NATIVE = (25,)
#: Every 2D world of the benchmark's ``swarm``, ``faults`` and ``beyond`` suites (the flow-carried
#: ones without the flow observed: the env's own information set), sizes 10-100 on the paper's
#: field, and the four faults. The carried worlds keep their own episode length (their boundary
#: stretches over the whole episode) and a small start jitter (their start is a blob of radius 0.1).
GENERALIST_2D = Mixture(
    name="generalist_2d",
    sizes=(10, 25, 25, 25, 50, 100),
    draws=(
        Draw("swarm", "paper_2d_swarm", {}, _ANY, 2.0),
        Draw("moving_a010", "paper_2d_time_varying", {"A0": 0.1}, _ANY, 1.0),
        Draw("moving_a015", "paper_2d_time_varying", {"A0": 0.15}, _ANY, 1.0),
        Draw("ellipse", "ellipse_2d", {}, _NATIVE, 1.0),
        Draw("random_field", "random_field_2d", {}, _NATIVE, 1.0),
        Draw("gyre", "gyre_2d", {"max_cycles": 1000, "start_jitter": 0.05}, _NATIVE, 1.5),
        Draw("random_gyre", "random_gyre_2d", {"max_cycles": 1000, "start_jitter": 0.05}, _NATIVE, 1.5),
        Draw("split_merge", "split_merge_2d", {"max_cycles": 2000}, _NATIVE, 1.0),
    ),
    faults=("clean", "clean", "noisy", "failures", "lossy", "lag"),
    # every 2D task of the benchmark's swarm, faults and beyond suites but the two that observe
    # the flow (another layout), with its overrides, on the run's evaluation seeds
    validation=tuple(benchmark_worlds(("swarm", "faults", "beyond"), skip=("observe_flow",))),
)
#: The paper's 3D worlds: the sphere, the moving sphere and the deforming one (a 5 x 25 grid of
#: agents each) and the curve (14 agents on a ring of links), read in a padded frame
#: (``local_padded`` in the recipe), whose layout is the union of theirs
#: (:data:`swarm_env.frames.PADDED_3D`).
GENERALIST_3D = Mixture(
    name="generalist_3d",
    sizes=(125, 125, 14, 14),
    draws=(
        Draw("surface", "paper_3d_surface", {"start_jitter": 0.1}, (125,), 1.0),
        Draw("moving", "paper_3d_time_varying", {"start_jitter": 0.1}, (125,), 1.0),
        Draw("deforming", "paper_3d_deforming", {"start_jitter": 0.1}, (125,), 1.0),
        Draw("curve", "paper_3d_curve", {"start_jitter": 0.1}, (14,), 1.0),
    ),
    faults=("clean",),
    validation=(
        ("surface_3d", "paper_3d_surface", {}),
        ("moving_3d", "paper_3d_time_varying", {}),
        ("deforming_3d", "paper_3d_deforming", {}),
        ("curve_3d", "paper_3d_curve", {}),
    ),
)


def long_episodes(mix: Mixture, size: int, max_cycles: int, name: str) -> Mixture:
    """``mix`` renamed ``name``, with every draw a slot of ``size`` agents may take run on
    ``max_cycles``-step episodes: each such draw is split in two, the same world for the other
    sizes and one for ``size`` alone with ``max_cycles`` (same weight, so each size draws its worlds
    with the same odds as before). A draw that sets its own ``max_cycles`` is left as it is."""
    draws: list[Draw] = []
    for d in mix.draws:
        if "max_cycles" in d.overrides or (d.sizes is not None and size not in d.sizes):
            draws.append(d)
            continue
        others = tuple(s for s in (d.sizes or sorted(set(mix.sizes))) if s != size)  # None: any slot's size
        if others:
            draws.append(replace(d, sizes=others))
        draws.append(replace(d, label=f"{d.label}_long", sizes=(size,), overrides={**d.overrides, "max_cycles": max_cycles}))
    return replace(mix, name=name, draws=tuple(draws))


#: :data:`GENERALIST_2D` with its N = 100 slot's paper worlds on 1000-step episodes (the
#: benchmark's length; they run 300 otherwise): the shipped model crowds at N = 100 after step 300,
#: which training never reaches there (:doc:`/guides/generalist`).
GENERALIST_2D_LONG100 = long_episodes(GENERALIST_2D, 100, 1000, "generalist_2d_long100")


#: :data:`GENERALIST_2D_LONG100` with twice the slots of 10 and of 25 agents (10, 10, 25 x 6, 50,
#: 100): the data of :mod:`agents.imitation`, where a round of 4,000 steps on the six slots of
#: :data:`GENERALIST_2D` holds a handful of episodes of each world the slots of 25 draw (the
#: ellipse's 1% of the samples came from about four).
GENERALIST_2D_WIDE = replace(GENERALIST_2D_LONG100, name="generalist_2d_wide", sizes=(10, 10, 25, 25, 25, 25, 25, 25, 50, 100))


def with_draw_overrides(mix: Mixture, labels: Sequence[str], overrides: Mapping[str, Any], name: str) -> Mixture:
    """``mix`` renamed ``name``, with ``overrides`` written over those of its draws labelled
    ``labels`` (reward terms included: a draw's overrides reach its env as the run's do). Labels
    match exactly: the ``<label>_long`` draws of :func:`long_episodes` are labels of their own. A
    label no draw has is a ``ValueError`` naming the mixture's labels."""
    if isinstance(labels, str):
        raise TypeError(f"labels must be a sequence of draw labels, got the string {labels!r}; write ({labels!r},)")
    known = [d.label for d in mix.draws]
    if missing := [lab for lab in labels if lab not in known]:
        raise ValueError(f"mixture {mix.name!r} has no draw {missing}; its draws are {known}")
    draws = tuple(replace(d, overrides={**d.overrides, **overrides}) if d.label in labels else d for d in mix.draws)
    return replace(mix, name=name, draws=draws)


def approach_twins(mix: Mixture, max_cycles: int, name: str) -> Mixture:
    """``mix`` renamed ``name``, with a twin ``<label>_approach`` of every draw that does not set its
    own ``max_cycles``: the same world, sizes and weight, run on ``max_cycles``-step episodes. Each
    such world then starts twice as often, so its approach (the steps until the swarm reaches the
    boundary) is a larger share of the data; the draws that set their own length are left alone."""
    twins = tuple(replace(d, label=f"{d.label}_approach", overrides={**d.overrides, "max_cycles": max_cycles})
                  for d in mix.draws if "max_cycles" not in d.overrides)
    return replace(mix, name=name, draws=(*mix.draws, *twins))


#: :data:`GENERALIST_2D_LONG100` with the separation ramp starting at 0.06 instead of 0.1 on the
#: two gyres only: their boundary is 0.063-0.070 per agent at N = 25, inside the ramp from 0.1, so
#: the common reward paid more for leaving it than for tracking it (:doc:`/guides/generalist`);
#: the other worlds keep the ramp that taught the policy its separation. Tried, not shipped.
GENERALIST_2D_GYRE_ROOM = with_draw_overrides(GENERALIST_2D_LONG100, ("gyre", "random_gyre"),
                                              {"separation_distance": 0.06}, "generalist_2d_gyre_room")
#: :data:`GENERALIST_2D_LONG100` with the two gyres drawn four times as often (weight 6 each): 12 of
#: the N = 25 slots' 19 units of weight instead of 3 of 10, for the shipped model loses most of its
#: agents on them in the first 60 steps (:doc:`/guides/generalist`). Tried, not shipped.
GENERALIST_2D_GYRE_HEAVY = replace(GENERALIST_2D_LONG100, name="generalist_2d_gyre_heavy", draws=tuple(
    replace(d, weight=6.0) if d.label in ("gyre", "random_gyre") else d for d in GENERALIST_2D_LONG100.draws))
#: :data:`GENERALIST_2D_LONG100` with a wide error term on the two gyres (``error_scale`` 0.1,
#: ``w_error`` 10, ``alive_bonus`` 3.0 there): off the blob the recipe's term pays 0.006 a step
#: for a tenth less error, this one 0.087, and 1.95 rather than 0.25 for going from 67% to 1%; the
#: shipped model overshoots the gyre's boundary and never comes back (:doc:`/guides/generalist`).
#: Tried, not shipped.
GENERALIST_2D_GYRE_WIDE = with_draw_overrides(GENERALIST_2D_LONG100, ("gyre", "random_gyre"),
                                              {"error_scale": 0.1, "w_error": 10, "alive_bonus": 3.0},
                                              "generalist_2d_gyre_wide")
#: :data:`GENERALIST_2D_GYRE_WIDE` at half the pull (``w_error`` 5, ``alive_bonus`` 1.5 on the
#: gyres): 0.043 a step for a tenth less error off the blob. Tried, not shipped.
GENERALIST_2D_GYRE_WIDE_HALF = with_draw_overrides(GENERALIST_2D_LONG100, ("gyre", "random_gyre"),
                                                   {"error_scale": 0.1, "w_error": 5, "alive_bonus": 1.5},
                                                   "generalist_2d_gyre_wide_half")
#: :data:`GENERALIST_2D_GYRE_WIDE_HALF` with the separation ramp of
#: :data:`GENERALIST_2D_GYRE_ROOM` on the gyres (from 0.06): the seeds whose wide term held the gyre
#: tighter crowded its short boundary (133-239 collisions an episode). Tried, not shipped.
GENERALIST_2D_GYRE_WIDE_ROOM = with_draw_overrides(GENERALIST_2D_GYRE_WIDE_HALF, ("gyre", "random_gyre"),
                                                   {"separation_distance": 0.06}, "generalist_2d_gyre_wide_room")
#: :data:`GENERALIST_2D_GYRE_WIDE_HALF` with three times the collision weight on the gyres
#: (``w_collision`` 90 there, on the recipe's 30): started from the shipped model, the half wide term
#: took ``gyre`` from 99.5% to 63.5% on one seed, at 45 collisions an episode. The second stage
#: ``generalist_2d_stage2`` trained on it (:mod:`agents.recipes`).
GENERALIST_2D_GYRE_WIDE_SPACED = with_draw_overrides(GENERALIST_2D_GYRE_WIDE_HALF, ("gyre", "random_gyre"),
                                                     {"w_collision": 90}, "generalist_2d_gyre_wide_spaced")
#: :data:`GENERALIST_2D_GYRE_WIDE_SPACED` with the actuator lag drawn four times as often (4 of 9
#: fault draws instead of 1 of 6): the shipped model's collisions under lag come as the swarm
#: reaches the boundary (steps 20-80), which a slot sees once an episode. Tried, not shipped.
GENERALIST_2D_LAG_HEAVY = replace(GENERALIST_2D_GYRE_WIDE_SPACED, name="generalist_2d_lag_heavy",
                                  faults=(*GENERALIST_2D_GYRE_WIDE_SPACED.faults, "lag", "lag", "lag"))
#: :data:`GENERALIST_2D_LAG_HEAVY` with a 100-step twin of each paper world of the slots of 10, 25
#: and 50 (:func:`approach_twins`; the N = 100 slot's and the carried worlds set their own
#: length): the shipped model's collisions under lag fall in steps 5-80, the approach, which was 7%
#: of an N = 25 slot's steps and is 13% here. Tried, not shipped.
GENERALIST_2D_APPROACH = approach_twins(GENERALIST_2D_LAG_HEAVY, 100, "generalist_2d_approach")
#: :data:`GENERALIST_3D` with four more slots of the curve: 84 of 334 agents on it instead of 28 of
#: 278, for the curve is the 3D world the shipped model is furthest from the best law on.
GENERALIST_3D_CURVE = replace(GENERALIST_3D, name="generalist_3d_curve", sizes=(125, 125, 14, 14, 14, 14, 14, 14))
#: :data:`GENERALIST_3D_CURVE` with a third slot of 125 for the spheres: a second stage on the curve
#: mixture held the curve tighter but collided more on the spheres. Tried, not shipped.
GENERALIST_3D_CURVE_SPHERES = replace(GENERALIST_3D_CURVE, name="generalist_3d_curve_spheres",
                                      sizes=(125, 125, 125, 14, 14, 14, 14, 14, 14))
#: :data:`GENERALIST_3D_CURVE` with the curve's reward doubled (``w_error`` 240 and ``alive_bonus``
#: 2.0 there, on the 3D recipe's 120 and 1.0: leaving still costs more than the error term): from
#: the base, doubling the pay for the hold took the curve from 1.55% to 0.92% on validation. Tried,
#: not shipped.
GENERALIST_3D_CURVE_PAID = with_draw_overrides(GENERALIST_3D_CURVE, ("curve",), {"w_error": 240, "alive_bonus": 2.0},
                                               "generalist_3d_curve_paid")
MIXTURES: dict[str, Mixture] = {m.name: m for m in (GENERALIST_2D, GENERALIST_3D, GENERALIST_2D_LONG100, GENERALIST_2D_WIDE,
                                                   GENERALIST_2D_GYRE_ROOM, GENERALIST_2D_GYRE_HEAVY, GENERALIST_2D_GYRE_WIDE,
                                                   GENERALIST_2D_GYRE_WIDE_HALF, GENERALIST_2D_GYRE_WIDE_ROOM,
                                                   GENERALIST_2D_GYRE_WIDE_SPACED, GENERALIST_2D_LAG_HEAVY, GENERALIST_2D_APPROACH,
                                                   GENERALIST_3D_CURVE, GENERALIST_3D_CURVE_SPHERES,
                                                   GENERALIST_3D_CURVE_PAID)}


def get_mixture(name: str) -> Mixture:
    """The mixture ``name``, or ``ValueError`` naming the known ones."""
    if name not in MIXTURES:
        raise ValueError(f"unknown training mixture {name!r}; expected one of {sorted(MIXTURES)}")
    return MIXTURES[name]


def describe(mix: Mixture) -> str:
    """``mix`` in a few lines: its slot sizes, each draw (weight, sizes, overrides), its faults
    and its validation worlds (what ``swarm-env train --train-mix list`` prints)."""
    lines = [f"{mix.name}: slots of {', '.join(map(str, mix.sizes))} agents; faults {', '.join(mix.faults)}"]
    for d in mix.draws:
        sizes = "any size" if d.sizes is None else "N = " + ", ".join(map(str, d.sizes))
        extra = f" {dict(d.overrides)}" if d.overrides else ""
        lines.append(f"  {d.label}: {d.scenario}{extra}, weight {d.weight:g}, {sizes}")
    lines.append(f"  validation: {', '.join(label for label, _, _ in mix.validation) or 'none'}")
    return "\n".join(lines)


def sized_overrides(scenario: str, n_agents: int) -> dict[str, Any]:
    """``n_agents`` and, for a ring start, the ring widened to keep the spacing of ``RING_SIZE``."""
    from swarm_env.scenarios import make_config

    base = make_config(scenario)
    out: dict[str, Any] = {"n_agents": n_agents}
    if type(base.start).__name__ in ("RingStart", "RandomRingStart") and n_agents > RING_SIZE:
        out["start_radius"] = base.start_radius * n_agents / RING_SIZE
    return out


class WorldMixVecEnv(MixVecEnv):
    """The worlds of ``mixture`` (a :class:`Mixture` or its name), drawn per slot and episode as
    the module docstring says; ``env_kwargs`` and ``overrides`` are those of every world."""

    def __init__(self, mixture: Mixture | str, *, seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
                 overrides: Mapping[str, Any] | None = None) -> None:
        from swarm_env.scenarios import make_config

        self.mixture = get_mixture(mixture) if isinstance(mixture, str) else mixture
        check_fault_kinds(self.mixture.fault_source, self.mixture.faults)
        layouts: dict[tuple, str] = {}
        for n in sorted(set(self.mixture.sizes)):
            if not self.mixture.draws_for(n):
                raise ValueError(f"mixture {self.mixture.name!r} has a slot of {n} agents and no world of that size")
            for d in self.mixture.draws_for(n):  # every world the run may draw, checked before it starts
                cfg = make_config(d.scenario, **{**dict(overrides or {}), **sized_overrides(d.scenario, n), **d.overrides})
                lay = BoundaryVecEnv(cfg, num_envs=1, **dict(env_kwargs or {})).obs_layout
                layouts.setdefault(tuple((k, s.start, s.stop) for k, s in lay.items()), f"{d.label} (N = {n})")
        if len(layouts) > 1:
            described = "; ".join(f"{who}: {[k for k, _, _ in lay]}" for lay, who in layouts.items())
            raise ValueError(f"the worlds of mixture {self.mixture.name!r} have {len(layouts)} observation layouts "
                             f"({described}); one policy takes one layout")
        super().__init__(self.mixture.sizes, seed=seed, env_kwargs=env_kwargs, overrides=overrides, salt=104729)

    def draw(self, m: int) -> tuple[str, dict[str, Any], str]:
        n = self.sizes[m]
        draws = self.mixture.draws_for(n)
        weights = np.array([d.weight for d in draws], dtype=float)
        pick = draws[int(self.rng.choice(len(draws), p=weights / weights.sum()))]
        kind = self.mixture.faults[int(self.rng.integers(len(self.mixture.faults)))]
        factor = float(self.rng.uniform(0.5, 1.5))
        overrides = {**sized_overrides(pick.scenario, n), **pick.overrides,
                     **fault_overrides(self.mixture.fault_source, kind, factor)}
        return pick.scenario, overrides, f"{pick.label}/{kind}"


def log_error_score(mean_errors: Sequence[float]) -> float:
    """``-mean(log10(mean error))`` over the validation worlds: the selection score of a mixture
    run (higher is better; one more unit is every world's error ten times smaller). Like the
    benchmark's normalised score it is on the log of the error, so a world with a large error
    does not drown the others; the per-agent reward it replaces weighs the alive bonus and the
    progress term alike in every world, and picked a model at 3 M agent-steps with 2.4 times
    the final model's mean error (``generalist_2d``, seed 0)."""
    return float(-np.mean(np.log10(np.maximum(np.asarray(mean_errors, dtype=float), 1e-12))))


def validation_world(run: Any, label: str, mixture: Mixture | str = "generalist_2d") -> Any:
    """The world ``run`` (an :class:`agents.runs.RunConfig`) is measured on at the validation world
    ``label`` of ``mixture``, as :func:`evaluate_mixture` builds it (``run.held_out_world`` of the
    world's scenario and overrides); a label the mixture does not validate on is a ``ValueError``
    naming those it does."""
    mix = get_mixture(mixture) if isinstance(mixture, str) else mixture
    worlds = {lab: (scenario, overrides) for lab, scenario, overrides in mix.validation}
    if label not in worlds:
        raise ValueError(f"mixture {mix.name!r} has no validation world {label!r}; expected one of {sorted(worlds)}")
    return run.held_out_world(*worlds[label])


def evaluate_mixture(policy_for: Any, config: Mapping[str, Any], steps: int | None = None) -> dict[str, float]:
    """Held-out evaluation on every validation world of the run's mixture.

    ``policy_for(world_config)`` gives the policy for a world. Each world runs
    ``config["eval_episodes"]`` episodes reset with the run's ``eval_seed``, with the training
    overrides, the world's own ``max_cycles`` and the evaluation overrides on top. Returns the
    mean over worlds of every metric of :func:`agents.runs.evaluate_held_out`, ``log_error_score``
    (:func:`log_error_score`, the selection score of a mixture run) and ``<label>/mean_error`` and
    ``<label>/collisions_after_5`` of each.
    """
    from agents.runs import RunConfig, evaluate_on

    run = RunConfig.of(config)
    mixture = get_mixture(config["train_mix"])
    rows: dict[str, dict[str, float]] = {}
    for label, _, _ in mixture.validation:
        world_config = validation_world(run, label, mixture)
        rows[label] = evaluate_on(policy_for(world_config), world_config, run, steps)
    keys = list(next(iter(rows.values())))
    out = {k: float(np.mean([row[k] for row in rows.values()])) for k in keys}
    out["log_error_score"] = log_error_score([row["mean_error"] for row in rows.values()])
    for label, row in rows.items():
        out[f"{label}/mean_error"] = row["mean_error"]
        out[f"{label}/collisions_after_5"] = row["collisions_after_5"]
    return out
