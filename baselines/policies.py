"""The paper's laws as scripted, decentralised policies on the env's observations.

| policy | paper | used on |
| --- | --- | --- |
| :class:`GradientTangentPolicy` | eq. (1), optionally with sparsing eq. (4) | ``paper_2d_single``, ``paper_2d_sparsing``, ``paper_2d_expanding`` |
| :class:`SnakePolicy` | eq. (12) (eqdisc2): ring snake + goal + travel + sparsing, 2D or 3D | ``paper_2d_swarm``, ``paper_2d_time_varying``, ``paper_3d_curve`` |
| :class:`SurfaceSnakePolicy` | eq. (ELtemp) on the periodic grid + goal + sparsing | ``paper_3d_surface``, ``paper_3d_time_varying`` |
| :class:`RandomPolicy` | none: uniform in the action box | evaluation floor (the one random policy: ``swarm-env eval`` and ``swarm-env demo`` use it) |

Every policy is ``policy(observations: dict[agent, obs]) -> dict[agent, action]`` and has the
array form ``policy.act_batch(obs)`` for observations shaped ``(..., D)``, returning velocities
``(..., dim)``. Each agent's action is computed from its own observation only, read through the
env's ``obs_layout`` (no global state); the dict is stacked and evaluated in one batched call.

## Settings

``setting="faithful"`` is the paper's literal law (with the sign fixes of PAPER_NOTES items 1 and
2); ``setting="tuned"`` is the best law found here. A setting only chooses defaults: any constant
passed explicitly wins (``0`` or ``None`` switch a tuned addition off where noted). The constants
every law shares are one frozen record, :class:`LawConstants`, checked once when it is built
(``policy.constants``).

| constant | faithful | tuned | meaning |
| --- | --- | --- | --- |
| ``k_p`` | 1 | 100 | fixed gain on ``-grad P`` (used when ``k_n = 0``; PAPER_NOTES item 4) |
| ``k_n`` | 0 | 40 | adaptive gain: goal ``-k_n (C - C0) g / abs(g)^2`` (:func:`~baselines.laws.goal_newton`) |
| ``goal_gradient`` | ``"C"`` | ``"C-C0"`` | ``g`` in ``grad P = 2 (C - C0) g``: the paper's ``P = f(C)``, or the exact gradient |
| ``goal_speed`` | None | 10 | cap on the goal term's speed (:func:`~baselines.laws.saturate`) |
| ``tangent`` | ``"C"`` | ``"C-C0"`` | travel along ``perp(grad C)`` (the paper) or ``perp(grad(C - C0))`` (item 5) |
| ``k_c`` | 0 | 50 | 3D curve: pull along ``curve_offset`` (:func:`~baselines.laws.curve_pull`) |
| ``k_s`` | 0 | 10 (2D ring) | spacing along the boundary (:func:`~baselines.laws.ring_spacing_term`) |
| ``band`` | None | 0.1 | within this estimated distance of the boundary, internal forces and sparsing act only along it (:meth:`along_boundary`) |
| ``cr`` | 10 | 5 | sparsing strength ``Cr`` (paper: 10; item 6: it dominates the goal) |
| ``sparsing_mode`` | ``"full"`` | ``"tangential"`` | push as in eq. (4), or along the boundary near it |
| ``contact_radius`` | 0 | 0.1 | closer than this the full push acts, with a slide apart in 2D (:func:`~baselines.laws.contact_slide`) |
| ``safe_distance`` | None | 0.06 | speed governor keeping pairs apart (:func:`~baselines.laws.collision_governor`) |
| ``max_speed`` | None | 12 | cap on the commanded speed, so that one step (0.12) stays short of the 4th neighbour the governor cannot see past |
| ``priority_band`` | None | None (0.2 on the paper set's 2D ring) | beyond this estimated distance of the boundary, internal forces and sparsing may not push an agent away from it (:func:`~baselines.laws.goal_priority`) |

On the paper's information set (``observe="paper"``: no ``grad_C0``) a law
reads what is there: ``g = grad C`` wherever the table says ``C-C0`` (the paper's ``P = f(C)``),
travel along the chord through the ring neighbours where ``perp(grad(C - C0))`` or
``curve_tangent`` is missing (:meth:`LawPolicy.tangent_source`), and the tuned setting takes
:data:`PAPER_SET_DEFAULTS` (``k_n = 100``, ``band = 0.3``, ``k_s = 0``), on the 2D ring
:data:`PAPER_SET_RING`, on a curve target :data:`PAPER_SET_CURVE_DEFAULTS`. The tuned surface snake is the same on both sets (:data:`SURFACE_TUNED`):
it descends along ``grad C``, and an agent lagging inside the sphere through its neighbours
moves out (the exact gradient stops agents at the spurious roots of the radial target inside
the sphere). :func:`both_ways` runs half the agents at ``-omega`` (the curve
"traveled ... in opposite directions", Sec. V).

The paper's constants are defaults in both: ``alpha = 0.01``, ``beta = 1e-4``, ``omega = 2``,
``lr = 0.5``; ``h = 0.1`` (item 3) and the cutoff ``R = 0.3`` (item 6) are this project's.

Why the tuned additions (each measured on the paper scenarios, see ``baselines.reproduce``): the
field's gradient on the circle ranges from 0.18 to 0.9, so no fixed ``k_p`` is both fast where it
is flat and stable where it is steep (``k_n``); descending from the centre, the gradient lines of
``C`` converge, the swarm bunches and the ring folds, and the paper's ``Cr = 10`` push then
throws agents off the boundary (``band``, ``sparsing_mode``, ``k_s``); a pair stacked across the
boundary travels together for ever (``contact_radius``); one Euler step at speed 10 is as long as
the start spacing 0.1 (``safe_distance``, ``max_speed``).

## The 3D curve

``paper_3d_curve``: ``P`` with ``C0`` taken on the curve is minimal on a whole surface through
the curve, and ``perp`` has no meaning in 3D. Both settings travel along the observed
``curve_tangent`` at speed ``omega``; the tuned setting adds the pull ``k_c * curve_offset`` to
the nearest curve point, which makes the curve itself (not the surface) the attractor, and uses
``h = 0.5`` (the agents' spacing along the unit curve) with no spacing term (the ring is spread
from the start; the figure-eight's crossing makes ``k_s`` counterproductive there). The faithful
setting keeps the paper's goal ``-grad P`` alone.

On the paper's information set the curve blocks stay (``paper_3d_curve-v1``: the paper gives its
agents the prescribed curve), so both settings travel along ``curve_tangent`` and the tuned one
pulls along ``curve_offset``; only ``grad_C0`` is missing. Without the curve blocks
(``paper_3d_curve-v0``) no law held the agents on the curve (over 30% mean error): ``P = 0``
holds at points 15% off the curve
(``tests/test_baselines.py::test_the_paper_set_cannot_locate_the_curve``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from baselines import laws
from swarm_env.config import check_seed

SETTINGS = ("faithful", "tuned")
#: The constants each setting chooses; see the module table.
SETTING_DEFAULTS: dict[str, dict[str, Any]] = {
    "faithful": {
        "k_p": 1.0,
        "k_n": 0.0,
        "goal_gradient": "C",
        "goal_speed": None,
        "tangent": "C",
        "k_c": 0.0,
        "k_s": 0.0,
        "band": None,
        "cr": 10.0,
        "sparsing_mode": "full",
        "contact_radius": 0.0,
        "safe_distance": None,
        "max_speed": None,
        "priority_band": None,
    },
    "tuned": {
        "k_p": 100.0,
        "k_n": 40.0,
        "goal_gradient": "C-C0",
        "goal_speed": 10.0,
        "tangent": "C-C0",
        "k_c": 50.0,
        "k_s": 10.0,
        "band": 0.1,
        "cr": 5.0,
        "sparsing_mode": "tangential",
        "contact_radius": 0.1,
        "safe_distance": 0.06,
        "max_speed": 12.0,
        "priority_band": None,
    },
}
#: The tuned setting's defaults on the paper's information set (``observe="paper"``: no
#: ``grad_C0``), where they differ (measured on ``paper_2d_swarm``, seed 0): the goal descends
#: ``C`` alone, so a steeper Newton rate keeps the travel along ``perp(grad C)`` or the ring chord
#: closer to the boundary (k_n = 40: 0.89% mean error after t = 0.63; 100: 0.17%), and the
#: internal forces act in full farther out (band 0.3). The ring's spacing term ``k_s`` is off
#: there (:class:`SnakePolicy`): along the ring chord it bunches the swarm (3.3% mean with it).
PAPER_SET_DEFAULTS: dict[str, dict[str, Any]] = {"tuned": {"k_n": 100.0, "band": 0.3}}
#: The same on a curve target, whose blocks the paper's set keeps (``paper_3d_curve-v1``): the
#: pull along ``curve_offset`` holds the agents, so the Newton rate stays at the tuned 40 (measured
#: on ``paper_3d_curve``, both ways, seed 0, every agent for t >= 1: worst 2.2% with k_n = 40,
#: 8.5% with 100).
PAPER_SET_CURVE_DEFAULTS: dict[str, dict[str, Any]] = {"tuned": {"band": 0.3}}
#: The tuned ring on the paper's set in 2D, where it differs from the tuned defaults (measured on
#: ``paper_2d_swarm`` and ``paper_2d_time_varying``, seed 0, then checked on start-jittered seeds):
#:
#: - ``alpha = 0.05`` (the paper's is 0.01). Descending ``C`` alone, an agent whose ``-grad C``
#:   points inwards first moves away from the circle; a stiffer ring brings it along with its
#:   neighbours (paper_2d_swarm: the worst agent at t = 0.63 goes from 15.8% to 0.8%).
#: - ``priority_band = 0.2`` (:func:`~baselines.laws.goal_priority`): farther than 0.2 from the
#:   circle (the agent's Newton estimate) neither the ring nor sparsing may push an agent away
#:   from it; nearer, the push back fades out linearly. The stiff ring and the sparsing push
#:   otherwise hold a lagging agent inside the circle against the capped goal term.
#: - ``contact_radius = 0.05`` (0.1 elsewhere): the full push of eq. (4) acts only on a pair
#:   closer than the env's own ``min_distance``; farther pushes go along the boundary.
#:
#: Together, on paper_2d_time_varying after t = 1 the agents off by more than 5% at some step fall
#: from 4 (A0 = 0.1) and 6 (A0 = 0.15) of 25 to none (baselines.reproduce).
PAPER_SET_RING: dict[str, float] = {"alpha": 0.05, "priority_band": 0.2, "contact_radius": 0.05}
#: The tuned surface snake on both sets.
#:
#: - The goal is the Newton descent of ``P = (C - C0)^2`` along ``grad C`` (the paper's
#:   ``P = f(C)``), with ``k_n = 100``, not along the exact ``grad(C - C0)``. With the radial
#:   target, ``C = C0`` also holds on sheets inside the sphere (PAPER_NOTES item 11). A Newton step
#:   along the exact gradient makes every simple root of ``C - C0`` attracting, and 15 of 125
#:   agents of ``paper_3d_surface`` stop on those sheets. Along ``grad C``, ``C - C0`` decays at
#:   the rate ``k_n grad C . grad(C - C0) / abs(grad C)^2``. That rate is ``k_n`` on the sphere, but
#:   at the first root inside each of the 8 start rays that hold one it is -0.89 to 0.80 times
#:   ``k_n`` (5 of the 8 below 0.06). Most agents leave those sheets, slowly, and some do not.
#: - ``lag_threshold = 0.03``, ``k_out = 2``: an escape from the inner sheets
#:   (:func:`~baselines.laws.neighbour_sphere`, :func:`~baselines.laws.lag_weight`). An agent
#:   lying more than 3% of its radius inside the least-squares sphere through its 12 grid
#:   neighbours has its goal term faded out. By 6% it is gone, replaced by a move outwards, away
#:   from the fitted centre, at speed ``k_out``. On the sphere, and on the slightly deformed sphere
#:   of ``paper_3d_deforming``, an agent lies on its neighbours' sphere and the goal acts alone.
#:   Nothing in the paper corresponds to this; it plays the part of Cohen's "balloon" force in
#:   deformable models, but acts only where the surface has a dimple. Threshold 0.01 misfires on the
#:   deforming sphere (10 of 125 off at the last step, full set).
#: - elasticity ``w10 = w01 = 0.01`` on both sets (the ring's ``alpha``; the paper gives no values).
#:   Before the escape, the paper set used 0.1 and ``band = 0.01`` to drag stuck agents out with
#:   their neighbours. With the escape, 0.1 leaves 2 of 125 agents 6.5% inside the sphere for good.
#:
#: Measured (``swarm-env reproduce``, seed 0, and start-jittered seeds in ``docs/guides/reproducing.md``): every
#: agent within 5% after t = 1 on paper_3d_surface, paper_3d_time_varying and paper_3d_deforming,
#: on both sets.
SURFACE_TUNED: dict[str, Any] = {"goal_gradient": "C", "k_n": 100.0, "lag_threshold": 0.03, "k_out": 2.0}
GRADIENTS = ("C", "C-C0")
SPARSING_MODES = ("full", "tangential")
#: Default ``h`` of the ring snake in 2D: about the start spacing of ``paper_2d_swarm`` (PAPER_NOTES item 3).
RING_H = 0.1
#: Default ``h`` on the 3D curve: about the spacing of 14 agents along the unit curve (length 7.64).
CURVE_H = 0.5
#: The time step the governor assumes when a policy is built without ``dt`` (the paper's).
PAPER_DT = 0.01


def setting_value(setting: str, name: str, value: Any) -> Any:
    """``value``, or the default of ``setting`` for constant ``name`` when ``value`` is None."""
    if setting not in SETTINGS:
        raise ValueError(f"setting must be one of {SETTINGS}, got {setting!r}")
    return SETTING_DEFAULTS[setting][name] if value is None else value


def _choice(name: str, value: Any, options: tuple[str, ...]) -> Any:
    if value not in options:
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def _number(name: str, value: Any, low: float = 0.0, strict: bool = False, optional: bool = False) -> float | None:
    """``value`` as a float, checked to be a finite number ``>= low`` (``> low`` if ``strict``);
    ``None`` passes if ``optional``. A NaN would pass every comparison of the law's checks."""
    if value is None and optional:
        return None
    ok = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
    if ok:
        value = float(value)
        ok = np.isfinite(value) and (value > low if strict else value >= low)
    if not ok:
        bound = f"> {low:g}" if strict else f">= {low:g}"
        raise ValueError(f"{name} must be {'None or ' if optional else ''}a finite number {bound}, got {value!r}")
    return value


def env_layout(env: Any) -> dict[str, slice]:
    """The observation layout of a PettingZoo env, a :class:`~swarm_env.world.World`, or anything
    with ``obs_layout`` (or ``layout``)."""
    for candidate in (env, getattr(env, "unwrapped", None), getattr(env, "env", None)):
        if candidate is None:
            continue
        layout = getattr(candidate, "obs_layout", None)
        if layout is None:
            layout = getattr(candidate, "layout", None)
        if isinstance(layout, Mapping):
            return dict(layout)
    raise TypeError(f"cannot find an observation layout (obs_layout) on {type(env).__name__}")


def env_config(env: Any) -> Any:
    """The :class:`~swarm_env.config.WorldConfig` of ``env`` (see :func:`env_layout`)."""
    for candidate in (env, getattr(env, "unwrapped", None), getattr(env, "env", None)):
        config = getattr(candidate, "config", None)
        if config is not None:
            return config
    raise TypeError(f"cannot find a config on {type(env).__name__}")


class BatchPolicy:
    """A policy with the array form ``act_batch(obs (..., D)) -> (..., dim)``; calling it with a
    PettingZoo-style ``{agent: obs}`` dict makes one batched call over the agents. Scripted,
    SB3 and RLlib policies all share this interface."""

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        """Velocities ``(..., dim)`` for observations ``(..., D)``."""
        raise NotImplementedError

    def __call__(self, observations: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """``{agent: action}`` for ``{agent: observation}``: one batched call over the agents."""
        if not isinstance(observations, Mapping):
            raise TypeError(
                f"observations must be a dict {{agent: observation}}, got {type(observations).__name__} "
                "(use act_batch for an array)"
            )
        agents = list(observations)
        if not agents:
            return {}
        arrays = [np.asarray(observations[a]) for a in agents]
        for a, x in zip(agents, arrays):
            if x.ndim != 1 or x.shape != arrays[0].shape:
                raise ValueError(
                    f"observation of agent {a!r} has shape {x.shape}; every agent's must be a vector "
                    f"of one size (agent {agents[0]!r}'s has shape {arrays[0].shape})"
                )
        actions = self.act_batch(np.stack(arrays))
        return {a: actions[i].astype(np.float32) for i, a in enumerate(agents)}


class ObservationPolicy(BatchPolicy):
    """Base class: the dict interface over :meth:`act_batch`, and the observation reader."""

    def __init__(self, layout: Mapping[str, slice], dim: int) -> None:
        if dim not in (2, 3):
            raise ValueError(f"dim must be 2 or 3, got {dim}")
        self.layout = dict(layout)
        self.dim = int(dim)
        self.obs_size = max(s.stop for s in self.layout.values())

    def read(self, obs: np.ndarray, name: str) -> np.ndarray:
        """The field ``name`` of observations ``(..., D)``; vector fields keep their last axis."""
        if name not in self.layout:
            raise ValueError(f"{type(self).__name__} needs the observation field {name!r}; this env has {sorted(self.layout)}")
        return obs[..., self.layout[name]]

    def read_vectors(self, obs: np.ndarray, name: str) -> np.ndarray:
        """A field of several ``dim``-vectors (links, neighbours) as ``(..., K, dim)``."""
        flat = self.read(obs, name)
        return flat.reshape(flat.shape[:-1] + (-1, self.dim))

    def check(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float64)
        if obs.shape[-1] != self.obs_size:
            raise ValueError(f"observations must end in size {self.obs_size} (the env's layout), got shape {obs.shape}")
        return obs



@dataclass(frozen=True)
class LawConstants:
    """The constants every law shares (:class:`LawPolicy`), checked once when the record is built.

    Build it with :meth:`of`, which fills in a setting's defaults (the module table); the fields
    are then plain values, and a bad one is a ``ValueError`` naming it and what it must be.

    | field | default | meaning |
    | --- | --- | --- |
    | ``k_p``, ``k_n``, ``goal_gradient``, ``goal_speed`` | setting | the goal term (eq. (1); module table) |
    | ``tangent``, ``k_c`` | setting | travel along ``perp(g)`` (which ``g``); pull to a 3D curve |
    | ``band``, ``cr``, ``sparsing_mode``, ``contact_radius``, ``safe_distance``, ``max_speed``, ``priority_band`` | setting | module table |
    | ``omega`` | 2.0 | speed along the boundary (the paper's); its sign chooses the direction |
    | ``sparsing`` | True | add eq. (4) over the proximity neighbours |
    | ``lr``, ``cutoff`` | 0.5, 0.3 | ``lr`` and the cutoff ``R`` of eq. (4) (the paper's ``lr``; PAPER_NOTES item 6) |
    | ``dt`` | None | the env's time step, for the governor and the stability checks (None: not checked) |
    """

    k_p: float
    k_n: float
    goal_gradient: str
    goal_speed: float | None
    tangent: str
    k_c: float
    band: float | None
    cr: float
    sparsing_mode: str
    contact_radius: float
    safe_distance: float | None
    max_speed: float | None
    priority_band: float | None
    omega: float = 2.0
    sparsing: bool = True
    lr: float = 0.5
    cutoff: float = 0.3
    dt: float | None = None

    def __post_init__(self) -> None:
        checked = {
            "dt": _number("dt", self.dt, strict=True, optional=True),
            "k_p": _number("k_p", self.k_p),
            "k_n": _number("k_n", self.k_n),
            "goal_gradient": _choice("goal_gradient", self.goal_gradient, GRADIENTS),
            "goal_speed": _number("goal_speed", self.goal_speed, optional=True),
            "omega": _number("omega", self.omega, low=-np.inf),  # the sign chooses the direction of travel
            "tangent": _choice("tangent", self.tangent, GRADIENTS),
            "k_c": _number("k_c", self.k_c),
            "band": _number("band", self.band, optional=True),
            "sparsing": bool(self.sparsing),
            "cr": _number("cr", self.cr),
            "lr": _number("lr", self.lr, strict=True),
            "cutoff": _number("cutoff", self.cutoff, strict=True),
            "sparsing_mode": _choice("sparsing_mode", self.sparsing_mode, SPARSING_MODES),
            "contact_radius": _number("contact_radius", self.contact_radius),
            "safe_distance": _number("safe_distance", self.safe_distance, optional=True),
            "max_speed": _number("max_speed", self.max_speed, optional=True),
            "priority_band": _number("priority_band", self.priority_band, optional=True),
        }
        for name, value in checked.items():
            object.__setattr__(self, name, value)  # frozen: the checked value replaces the given one

    @classmethod
    def of(cls, setting: str, **given: Any) -> LawConstants:
        """The constants of ``setting`` with ``given`` in place of its defaults; ``None`` for a
        constant the setting chooses keeps the setting's value. An unknown name is a ``TypeError``
        listing the valid ones."""
        if setting not in SETTINGS:
            raise ValueError(f"setting must be one of {SETTINGS}, got {setting!r}")
        names = [f.name for f in fields(cls)]
        unknown = sorted(set(given) - set(names))
        if unknown:
            raise TypeError(f"unknown law constant(s) {', '.join(unknown)}; expected some of: {', '.join(names)}")
        chosen = {name: SETTING_DEFAULTS[setting][name] for name in names if name in SETTING_DEFAULTS[setting]}
        chosen.update((name, value) for name, value in given.items() if value is not None or name not in chosen)
        return cls(**chosen)


class LawPolicy(ObservationPolicy):
    """The terms every law shares: the goal (eq. (1)), travel along the boundary, sparsing
    (eq. (4)) and the tuned additions of the module table. Subclasses add internal forces.

    ``constants`` are fields of :class:`LawConstants` (``setting`` fills in the rest); the record
    is ``self.constants``. A law states its own defaults in ``LAW_DEFAULTS`` and, in
    ``FIXED_CONSTANTS``, the constants it does not take (its law has no such term).
    """

    #: This law's defaults where they differ from :class:`LawConstants`'.
    LAW_DEFAULTS: ClassVar[dict[str, Any]] = {}
    #: Constants this law sets itself and refuses as arguments.
    FIXED_CONSTANTS: ClassVar[dict[str, Any]] = {}

    def __init__(self, layout: Mapping[str, slice], dim: int, setting: str = "tuned", **constants: Any) -> None:
        super().__init__(layout, dim)
        refused = sorted(set(constants) & set(self.FIXED_CONSTANTS))
        if refused:
            raise TypeError(f"{type(self).__name__} takes no {', '.join(refused)} (its law has no such term)")
        self.setting = setting
        paper_set = {}
        if "grad_C0" not in layout:
            defaults = PAPER_SET_CURVE_DEFAULTS if "curve_offset" in layout else PAPER_SET_DEFAULTS
            paper_set = defaults.get(setting, {})
        self.constants = LawConstants.of(
            setting, **{**self.LAW_DEFAULTS, **paper_set, **constants, **self.FIXED_CONSTANTS}
        )
        #: a curve target whose blocks the agent observes (both information sets)
        self.curve = "curve_offset" in self.layout
        #: the information set: without grad_C0 (observe="paper") g = grad C everywhere
        self.knows_grad_c0 = "grad_C0" in self.layout
        self.ring = self._link_count() == 4
        if self.constants.sparsing and "proximity_rel" not in self.layout:
            raise ValueError("sparsing needs proximity observations (proximity_k > 0 in the env)")

    # ------------------------------------------------------------------ what the agent senses
    def level_gradient(self, obs: np.ndarray, which: str) -> np.ndarray:
        """``grad C`` (``which="C"``) or ``grad(C - C0)`` (``"C-C0"``). Without ``grad_C0`` in
        the observation (``observe="paper"``) both are ``grad C``: the paper's ``P = f(C)``,
        with no term for ``C0``'s dependence on the position."""
        grad_c = self.read(obs, "grad_C")
        if which == "C" or not self.knows_grad_c0:
            return grad_c
        return grad_c - self.read(obs, "grad_C0")

    def gradient_scale(self, obs: np.ndarray, which: str) -> np.ndarray | None:
        """The size of the terms :meth:`level_gradient` subtracts (for the relative guard of
        :func:`baselines.laws.defined`), or None for ``grad C`` alone."""
        if which == "C" or not self.knows_grad_c0:
            return None
        return np.linalg.norm(self.read(obs, "grad_C"), axis=-1) + np.linalg.norm(self.read(obs, "grad_C0"), axis=-1)

    def level_difference(self, obs: np.ndarray) -> np.ndarray:
        """``C - C0`` at the agent, ``(...)``: the observed float64 difference where the target
        adds it (block ``C_minus_C0``), else the difference of the two float32 values."""
        if "C_minus_C0" in self.layout:
            return self.read(obs, "C_minus_C0")[..., 0]
        return self.read(obs, "C")[..., 0] - self.read(obs, "C0")[..., 0]

    def tangent_source(self) -> str:
        """Where the direction of travel comes from: ``"curve"`` (the observed ``curve_tangent``),
        ``"ring"`` (:func:`~baselines.laws.ring_chord_tangent`: on a 3D ring without curve blocks,
        and in 2D when ``tangent="C-C0"`` but ``grad_C0`` is not observed), ``"C"`` or ``"C-C0"``
        (``perp(g)``), or ``"none"`` (a sphere)."""
        if "curve_tangent" in self.layout:
            return "curve"
        if self.dim == 3:
            return "ring" if self.ring else "none"
        if self.constants.tangent == "C-C0" and not self.knows_grad_c0 and self.ring:
            return "ring"
        return self.constants.tangent

    def boundary_tangent(self, obs: np.ndarray) -> np.ndarray:
        """Unit tangent of the boundary as the agent senses it (:meth:`tangent_source`). The ring
        chord is turned, in 2D, to the side ``perp(grad C)`` points to, the paper's direction of
        travel; in 3D it points to the next agent of the ring."""
        source = self.tangent_source()
        if source == "curve":
            return self.read(obs, "curve_tangent")
        if source == "none":
            return np.zeros(obs.shape[:-1] + (self.dim,))
        if source == "ring":
            chord = laws.ring_chord_tangent(self.read_vectors(obs, "link_rel"), self.read(obs, "link_mask"))
            if self.dim == 2:
                side = np.sum(chord * laws.perp(self.read(obs, "grad_C")), axis=-1, keepdims=True)
                chord = np.where(side < 0, -chord, chord)
            return chord
        return laws.tangential_term(self.level_gradient(obs, source), 1.0, self.gradient_scale(obs, source))

    def boundary_normal(self, obs: np.ndarray) -> np.ndarray:
        """The agent's estimate of the boundary's normal, pointing to where ``C > C0``:
        ``grad(C - C0)`` when it observes ``grad_C0``; on the paper's set in 2D with ring links,
        the ring chord turned by 90 degrees towards ``grad C``; else ``grad C``."""
        if self.knows_grad_c0 or not (self.ring and self.dim == 2):
            return self.level_gradient(obs, "C-C0")
        grad_c = self.read(obs, "grad_C")
        normal = -laws.perp(laws.ring_chord_tangent(self.read_vectors(obs, "link_rel"), self.read(obs, "link_mask")))
        side = np.sum(normal * grad_c, axis=-1, keepdims=True)
        normal = np.where(side < 0, -normal, normal)
        return np.where(np.linalg.norm(normal, axis=-1, keepdims=True) > 0, normal, grad_c)

    def boundary_distance(self, obs: np.ndarray) -> np.ndarray:
        """The agent's own estimate of its distance to the boundary, ``(...)``: ``abs(curve_offset)``
        on a curve, else the Newton step ``abs(C - C0) / abs(g)``, ``g = grad(C - C0)`` (``grad C``
        on the paper's set)."""
        if self.curve:
            return np.linalg.norm(self.read(obs, "curve_offset"), axis=-1)
        g = np.linalg.norm(self.level_gradient(obs, "C-C0"), axis=-1)
        return np.abs(self.level_difference(obs)) / np.maximum(g, laws.TINY)

    def along_boundary(self, obs: np.ndarray, force: np.ndarray) -> np.ndarray:
        """``force`` with its part across the boundary faded out near it (not in the paper).

        Within ``band`` of the boundary (the agent's estimate, :meth:`boundary_distance`) only the
        part along the boundary is kept (along ``curve_tangent`` on a curve, orthogonal to
        ``grad(C - C0)`` elsewhere); beyond ``band`` the whole force acts, linearly in between.
        A disordered ring then only reorders along the boundary instead of pulling agents off
        it, while agents far from it are still pulled by their neighbours. ``band=None``: the
        force unchanged.
        """
        if not self.constants.band:
            return force
        if self.tangent_source() in ("curve", "ring") and self.dim == 3:
            tangent = self.boundary_tangent(obs)
            along = np.sum(force * tangent, axis=-1, keepdims=True) * tangent
        else:
            along = laws.tangential_projection(force, self.boundary_normal(obs), self.gradient_scale(obs, "C-C0"))
        with np.errstate(over="ignore", divide="ignore"):  # a flat field's distance is huge or inf: weight 1, as meant
            weight = np.clip(self.boundary_distance(obs) / self.constants.band, 0.0, 1.0)[..., None]
        return along + weight * (force - along)

    # ------------------------------------------------------------------ the terms
    def goal(self, obs: np.ndarray) -> np.ndarray:
        """The goal term (eq. (1): ``-k_p grad P``, or the adaptive :func:`~baselines.laws.goal_newton`
        when ``k_n`` is set), capped at ``goal_speed``."""
        c = self.read(obs, "C")[..., 0]
        c0 = self.read(obs, "C0")[..., 0]
        which = self.constants.goal_gradient
        g = self.level_gradient(obs, which)
        if self.constants.k_n:
            diff = self.level_difference(obs)
            goal = laws.goal_newton(c, c0, g, self.constants.k_n, self.gradient_scale(obs, which), diff)
        else:
            goal = laws.goal_descent(c, c0, g, self.constants.k_p)
        return laws.saturate(goal, self.constants.goal_speed)

    def travel(self, obs: np.ndarray) -> np.ndarray:
        """Travel along the boundary: ``omega perp(g)/abs(g)`` (or the ring chord) in 2D,
        ``omega * curve_tangent + k_c * curve_offset`` on a 3D curve, nothing on a sphere."""
        velocity = np.zeros(obs.shape[:-1] + (self.dim,))
        if self.constants.omega:
            velocity = velocity + self.constants.omega * self.boundary_tangent(obs)
        if self.curve and self.constants.k_c:
            velocity = velocity + laws.curve_pull(self.read(obs, "curve_offset"), self.constants.k_c)
        return velocity

    def goal_and_travel(self, obs: np.ndarray) -> np.ndarray:
        """:meth:`goal` plus :meth:`travel`."""
        return self.goal(obs) + self.travel(obs)

    def sparsing_velocity(self, obs: np.ndarray) -> np.ndarray:
        """Eq. (4) over the observed proximity neighbours (zero when sparsing is off).

        ``sparsing_mode="full"``: the paper's push. ``"tangential"``: pushes from neighbours
        farther than ``contact_radius`` go through :meth:`along_boundary`; closer ones act in
        full, plus (2D) the :func:`~baselines.laws.contact_slide` that separates a stacked pair.
        """
        if not self.constants.sparsing:
            return np.zeros(obs.shape[:-1] + (self.dim,))
        rel = self.read_vectors(obs, "proximity_rel")
        pushes = laws.sparsing_pushes(rel, self.read(obs, "proximity_mask"), self.constants.cr, self.constants.lr, self.constants.cutoff)
        if self.constants.sparsing_mode == "full":
            return pushes.sum(axis=-2)
        contact = (np.linalg.norm(rel, axis=-1) < self.constants.contact_radius)[..., None]
        far = np.where(contact, 0.0, pushes).sum(axis=-2)
        near = np.where(contact, pushes, 0.0)
        if self.dim == 2:
            near = near + laws.contact_slide(near, rel, self.boundary_normal(obs), self.boundary_tangent(obs))
        return self.along_boundary(obs, far) + near.sum(axis=-2)

    def govern(self, obs: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """:func:`baselines.laws.collision_governor` on the final velocity, when sparsing is on and
        ``safe_distance`` is set (time step ``dt``, or the paper's 0.01 if the policy has none)."""
        if not self.constants.sparsing or not self.constants.safe_distance:
            return velocity
        dt = PAPER_DT if self.constants.dt is None else self.constants.dt
        rel = self.read_vectors(obs, "proximity_rel")
        return laws.collision_governor(velocity, rel, self.read(obs, "proximity_mask"), dt, self.constants.safe_distance)

    def internal_force(self, obs: np.ndarray) -> np.ndarray:
        """The swarm's internal (snake) force; none for eq. (1)."""
        return np.zeros(obs.shape[:-1] + (self.dim,))

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        obs = self.check(obs)
        goal = self.goal(obs)
        others = self.internal_force(obs) + self.sparsing_velocity(obs)
        if self.constants.priority_band:
            # the goal first: beyond priority_band of the boundary nothing pushes the agent away from it
            weight = np.clip(self.boundary_distance(obs) / self.constants.priority_band, 0.0, 1.0)[..., None]
            others = laws.goal_priority(others, goal, weight)
        velocity = goal + self.travel(obs) + others
        return self.govern(obs, laws.saturate(velocity, self.constants.max_speed))

    def _check_time_step(self, internal_bound: float, internal: str) -> None:
        """Refuse a ``dt`` at or above the forward-Euler bound of the internal forces
        (``internal_bound``; ``internal`` names its formula) or of the whole law
        (:func:`baselines.laws.law_stability_bound`: the internal forces plus the goal's ``k_n``
        and, on a curve, the pull ``k_c``). Sets ``internal_bound`` and ``stability_bound``."""
        self.internal_bound = internal_bound
        rates = [self.constants.k_n] + ([self.constants.k_c] if self.curve else [])
        self.stability_bound = laws.law_stability_bound(internal_bound, *rates)
        if self.constants.dt is None:
            return
        at = 1.0 - 1e-12  # a dt equal to a bound up to rounding is at the bound
        if self.constants.dt >= internal_bound * at:
            raise ValueError(
                f"dt = {self.constants.dt} is at or above the forward-Euler stability bound of the {internal} "
                f"= {internal_bound:.6g}; use a smaller dt or a larger h"
            )
        if self.constants.dt >= self.stability_bound * at:
            raise ValueError(
                f"dt = {self.constants.dt} is at or above the forward-Euler stability bound of the whole law, "
                f"dt < 2 / (2 / {internal_bound:.6g} + k_n{' + k_c' if self.curve else ''}) = {self.stability_bound:.6g} "
                f"(internal forces' bound {internal_bound:.6g}, k_n = {self.constants.k_n}"
                f"{f', k_c = {self.constants.k_c}' if self.curve else ''}); use a smaller dt or smaller gains"
            )

    def _link_count(self) -> int:
        if "link_mask" not in self.layout:
            return 0
        s = self.layout["link_mask"]
        return s.stop - s.start


class GradientTangentPolicy(LawPolicy):
    """Eq. (1): ``dv/dt = -k_p grad P + omega perp(g) / abs(g)``, plus sparsing (eq. (4)) if on.

    | argument | default | meaning |
    | --- | --- | --- |
    | ``setting`` | ``"tuned"`` | ``"faithful"`` or ``"tuned"`` (module table) |
    | ``**constants`` | :class:`LawConstants` | the shared constants; this law's ``sparsing`` defaults to False (on for ``paper_2d_sparsing``) |

    ``dt`` at or above ``2 / k_n`` (:func:`baselines.laws.law_stability_bound`) is a ``ValueError``.

    The paper integrates eq. (1) with Runge-Kutta; the env steps forward Euler (PAPER_NOTES
    item 9).
    """

    LAW_DEFAULTS: ClassVar[dict[str, Any]] = {"sparsing": False}

    def __init__(self, layout: Mapping[str, slice], dim: int, *, setting: str = "tuned", **constants: Any) -> None:
        super().__init__(layout, dim, setting, **constants)
        self._check_time_step(float("inf"), "internal forces (none)")


class SnakePolicy(LawPolicy):
    """Eq. (12) (eqdisc2) on the ring, in 2D or 3D:

    ``dx_i/dt = alpha/h^2 D2 x_i - beta/h^4 D4 x_i - k_p grad P + travel + sparsing``

    with ``D2``, ``D4`` the periodic second and fourth differences over the ring links
    ``i-2 .. i+2`` (:func:`baselines.laws.ring_snake_term`), the goal and travel terms of
    :meth:`LawPolicy.goal_and_travel`, and eq. (4) over the proximity neighbours. The tuned
    setting adds the spacing term ``k_s`` and fades the internal force across the boundary
    within ``band`` of it.

    | argument | default | meaning |
    | --- | --- | --- |
    | ``setting`` | ``"tuned"`` | ``"faithful"`` or ``"tuned"`` (module table) |
    | ``alpha``, ``beta`` | 0.01, 1e-4 | elasticity and rigidity (the paper's values; tuned on the paper's set in 2D: ``alpha = 0.05``, :data:`PAPER_SET_RING`) |
    | ``h`` | 0.1 (2D), 0.5 (3D curve) | spacing of the discretisation (PAPER_NOTES item 3: ``1/N`` is unstable) |
    | ``k_s`` | setting (0 on the curve) | spacing along the boundary |
    | ``**constants`` | :class:`LawConstants` | the shared constants (``sparsing`` on: eq. (4) is part of eq. (eqdisc2)) |

    ``dt`` at or above ``h^4 / (8 beta + 2 alpha h^2)``, or the bound of the whole law with the
    goal gains (:func:`baselines.laws.law_stability_bound`), is a ``ValueError``.
    """

    def __init__(
        self,
        layout: Mapping[str, slice],
        dim: int,
        *,
        setting: str = "tuned",
        alpha: float | None = None,
        beta: float = 1e-4,
        h: float | None = None,
        k_s: float | None = None,
        **constants: Any,
    ) -> None:
        paper_ring = setting == "tuned" and "grad_C0" not in layout and dim == 2
        if paper_ring:
            for name in ("priority_band", "contact_radius"):
                constants.setdefault(name, PAPER_SET_RING[name])
        super().__init__(layout, dim, setting, **constants)
        if self._link_count() != 4:
            raise ValueError(f"SnakePolicy needs the ring topology (4 links per agent), this env has {self._link_count()}")
        h = (CURVE_H if self.curve else RING_H) if h is None else h
        if alpha is None:
            alpha = PAPER_SET_RING["alpha"] if paper_ring else 0.01
        self.alpha, self.beta = _number("alpha", alpha), _number("beta", beta)
        self.h = _number("h", h, strict=True)
        # on the curve the spacing term fights the figure-eight's crossing (measured): off there
        # and on the paper's information set, where it runs along the ring chord (PAPER_SET_DEFAULTS)
        off = k_s is None and (self.curve or not self.knows_grad_c0)
        self.k_s = _number("k_s", 0.0 if off else setting_value(setting, "k_s", k_s))
        self._check_time_step(
            laws.ring_stability_bound(self.alpha, self.beta, self.h),
            f"ring snake, dt < h^4 / (8 beta + 2 alpha h^2) (h = {self.h}, alpha = {self.alpha}, beta = {self.beta})",
        )

    def internal_force(self, obs: np.ndarray) -> np.ndarray:
        """``alpha/h^2 D2 - beta/h^4 D4`` (+ ``k_s`` spacing) from the observed ring links."""
        rel = self.read_vectors(obs, "link_rel")
        force = laws.ring_snake_term(rel, self.alpha, self.beta, self.h)
        if self.k_s:
            force = force + laws.ring_spacing_term(rel, self.boundary_tangent(obs), self.k_s)
        return self.along_boundary(obs, force)


class SurfaceSnakePolicy(LawPolicy):
    """Eq. (ELtemp) on the periodic ``ns x nr`` grid, plus sparsing:

    ``dv/dt = w10 v_ss + w01 v_rr - 2 w11 v_ssrr - w20 v_ssss - w02 v_rrrr - k_p grad P + sparsing``

    (:func:`baselines.laws.surface_snake_term`). The paper's surface law has no travel term (a
    sphere has no preferred direction), so neither has this one.

    | argument | default | meaning |
    | --- | --- | --- |
    | ``setting`` | ``"tuned"`` | ``"faithful"`` or ``"tuned"`` (module table) |
    | ``w10``, ``w01`` | 0.01, 0.01 | elasticity (the ring's ``alpha``; the paper gives no values) |
    | ``w11`` | 1e-4 | resistance to twist |
    | ``w20``, ``w02`` | 1e-4, 1e-4 | rigidity (the ring's ``beta``) |
    | ``h_s``, ``h_r`` | 1.0, 0.2 | grid spacings: the start spacings of ``paper_3d_surface`` (``0.8 * 2 pi / 5``, ``0.8 * 2 pi / 25``) |
    | ``lag_threshold``, ``k_out`` | faithful: 0 (off); tuned: 0.03, 2 (:data:`SURFACE_TUNED`) | the escape of an agent lagging inside the sphere through its neighbours (:meth:`goal`) |
    | ``**constants`` | :class:`LawConstants` | the shared constants but ``omega``, ``tangent`` and ``k_c`` (no travel); ``cutoff`` defaults to 0.05, below the grid's tightest spacing (about 0.06 near the poles) |

    ``dt`` at or above :func:`baselines.laws.surface_stability_bound`, or the bound of the whole
    law (:func:`baselines.laws.law_stability_bound`), is a ``ValueError``.
    """

    LAW_DEFAULTS: ClassVar[dict[str, Any]] = {"cutoff": 0.05}
    # a sphere has no preferred direction: no travel term (tangent None: the setting's, unused)
    FIXED_CONSTANTS: ClassVar[dict[str, Any]] = {"omega": 0.0, "tangent": None, "k_c": 0.0}

    def __init__(
        self,
        layout: Mapping[str, slice],
        dim: int,
        *,
        setting: str = "tuned",
        w10: float | None = None,
        w01: float | None = None,
        w11: float = 1e-4,
        w20: float = 1e-4,
        w02: float = 1e-4,
        h_s: float = 1.0,
        h_r: float = 0.2,
        lag_threshold: float | None = None,
        k_out: float | None = None,
        **constants: Any,
    ) -> None:
        tuned = setting == "tuned"
        if tuned:
            for name in ("goal_gradient", "k_n"):
                constants.setdefault(name, SURFACE_TUNED[name])
        super().__init__(layout, dim, setting, **constants)
        w10 = 0.01 if w10 is None else w10
        w01 = 0.01 if w01 is None else w01
        self.lag_threshold = _number("lag_threshold", (SURFACE_TUNED["lag_threshold"] if tuned else 0.0) if lag_threshold is None else lag_threshold)
        self.k_out = _number("k_out", (SURFACE_TUNED["k_out"] if tuned else 0.0) if k_out is None else k_out)
        if self._link_count() != 12:
            raise ValueError(f"SurfaceSnakePolicy needs the grid topology (12 links per agent), this env has {self._link_count()}")
        weights = {"w10": w10, "w01": w01, "w11": w11, "w20": w20, "w02": w02}
        self.weights = {name: _number(name, w) for name, w in weights.items()}
        self.h_s, self.h_r = _number("h_s", h_s, strict=True), _number("h_r", h_r, strict=True)
        self._check_time_step(
            laws.surface_stability_bound(**self.weights, h_s=self.h_s, h_r=self.h_r),
            "surface snake, dt < 2 / lambda_max "
            f"(lambda_max = 4 w10/h_s^2 + 4 w01/h_r^2 + 32 w11/(h_s^2 h_r^2) + 16 w20/h_s^4 + 16 w02/h_r^4, "
            f"h_s = {self.h_s}, h_r = {self.h_r}, {self.weights})",
        )

    def goal(self, obs: np.ndarray) -> np.ndarray:
        """The goal term of :meth:`LawPolicy.goal`, faded out, and replaced by a move outwards at
        speed ``k_out``, where the agent lags inside the sphere through its grid neighbours by
        more than ``lag_threshold`` (:func:`~baselines.laws.lag_weight`; not in the paper: the
        escape from the spurious roots of :data:`SURFACE_TUNED`). Off when ``k_out`` or
        ``lag_threshold`` is 0."""
        goal = super().goal(obs)
        if not (self.k_out and self.lag_threshold):
            return goal
        centre, radius = laws.neighbour_sphere(self.read_vectors(obs, "link_rel"), self.read(obs, "link_mask"))
        weight, outward = laws.lag_weight(centre, radius, self.lag_threshold)
        return (1.0 - weight) * goal + weight * self.k_out * outward

    def internal_force(self, obs: np.ndarray) -> np.ndarray:
        """Eq. (ELtemp)'s internal terms from the observed grid links."""
        force = laws.surface_snake_term(self.read_vectors(obs, "link_rel"), **self.weights, h_s=self.h_s, h_r=self.h_r)
        return self.along_boundary(obs, force)


class RandomPolicy(ObservationPolicy):
    """Velocities uniform in the action box ``[-v_max, v_max]^dim``, from a seeded generator."""

    def __init__(self, layout: Mapping[str, slice], dim: int, *, v_max: float, seed: int | None = 0) -> None:
        super().__init__(layout, dim)
        self.v_max = _number("v_max", v_max, strict=True)
        self.rng = np.random.default_rng(check_seed(seed))

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        obs = self.check(obs)
        return self.rng.uniform(-self.v_max, self.v_max, obs.shape[:-1] + (self.dim,))


class PolicyPerAgent(BatchPolicy):
    """Agent ``i`` driven by ``policies[groups[i]]``: each agent runs its own law on its own
    observation (the agent axis is the second to last of the observations ``(..., N, D)``).

    | argument | meaning |
    | --- | --- |
    | ``policies`` | the laws, one per group |
    | ``groups`` | ``(N,)`` ints: the group of each agent |
    """

    def __init__(self, policies: list[BatchPolicy], groups: np.ndarray) -> None:
        groups = np.asarray(groups)
        if not policies or groups.ndim != 1 or not np.issubdtype(groups.dtype, np.integer):
            raise ValueError(f"PolicyPerAgent needs policies and a 1-D int array of groups, got {len(policies)} policies, groups {groups!r}")
        if groups.min() < 0 or groups.max() >= len(policies):
            raise ValueError(f"groups must lie in 0 .. {len(policies) - 1} (one per policy), got {sorted(set(groups.tolist()))}")
        self.policies, self.groups = list(policies), groups

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs)
        if obs.ndim < 2 or obs.shape[-2] != self.groups.size:
            raise ValueError(f"observations must be shaped (..., {self.groups.size}, D) (one row per agent), got {obs.shape}")
        out = None
        for k, policy in enumerate(self.policies):
            act = policy.act_batch(obs)
            out = act if out is None else np.where((self.groups == k)[:, None], act, out)
        return out


def both_ways(name: str, env: Any, **constants: Any) -> PolicyPerAgent:
    """The law ``name`` with the first half of the agents travelling at ``omega`` and the other
    half at ``-omega``: Sec. V, "the target curve is traveled by the swarmers in opposite
    directions" (the paper does not say which agents go which way; here the two halves of the
    ring). The ring's internal forces are off (``alpha = beta = 0``: two halves passing each
    other leave no ring order to keep) and so is the collision governor (``safe_distance = 0``:
    on a curve it stops a head-on pair for good); sparsing still pushes a meeting pair round each
    other. Constants given explicitly win."""
    omega = constants.pop("omega", 2.0)
    constants = {"alpha": 0.0, "beta": 0.0, "safe_distance": 0.0, **constants}
    n = env_config(env).n_agents
    groups = (np.arange(n) >= n // 2).astype(np.int64)
    return PolicyPerAgent([make_policy(name, env, omega=omega, **constants), make_policy(name, env, omega=-omega, **constants)], groups)


POLICY_NAMES = (
    "snake",
    "snake-faithful",
    "surface-snake",
    "surface-snake-faithful",
    "gradient-tangent",
    "gradient-tangent-faithful",
    "random",
)


def make_policy(name: str, env: Any, **constants: Any) -> ObservationPolicy:
    """Build the policy ``name`` for ``env`` (a PettingZoo env, a ``World``, or anything with
    ``obs_layout`` and ``config``); ``constants`` go to the policy's constructor.

    | name | policy |
    | --- | --- |
    | ``snake`` | :class:`SnakePolicy`, tuned; :class:`SurfaceSnakePolicy` when the env's topology is ``"grid"`` |
    | ``snake-faithful`` | the same, faithful |
    | ``surface-snake``, ``surface-snake-faithful`` | :class:`SurfaceSnakePolicy` |
    | ``gradient-tangent``, ``gradient-tangent-faithful`` | :class:`GradientTangentPolicy` |
    | ``random`` | :class:`RandomPolicy` (``seed`` constant, default 0) |

    The env's ``dt`` is passed on (unless given), so an unstable snake raises ``ValueError``.
    """
    if name not in POLICY_NAMES:
        raise ValueError(f"unknown policy {name!r}; valid names: {', '.join(POLICY_NAMES)}")
    layout = env_layout(env)
    config = env_config(env)
    if name == "random":
        return RandomPolicy(layout, config.dim, v_max=config.v_max, **constants)
    if "setting" in constants:
        raise TypeError("the setting is part of the name (e.g. 'snake' or 'snake-faithful'), not a constant")
    base = name.removesuffix("-faithful")
    setting = "faithful" if name.endswith("-faithful") else "tuned"
    constants.setdefault("dt", config.dt)
    if base == "gradient-tangent":
        return GradientTangentPolicy(layout, config.dim, setting=setting, **constants)
    if base == "surface-snake" or (base == "snake" and config.topology.kind == "grid"):
        return SurfaceSnakePolicy(layout, config.dim, setting=setting, **constants)
    return SnakePolicy(layout, config.dim, setting=setting, **constants)
