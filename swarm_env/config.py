"""The configuration of one world: every parameter a scenario sets, with the paper's names.

A :class:`WorldConfig` is plain data. :mod:`swarm_env.scenarios` holds the named presets; any
field can be overridden by keyword there, and an unknown keyword is an error listing these fields.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from swarm_env.fields import FieldMotion
from swarm_env.topology import TOPOLOGIES

TARGET_KINDS = ("circle", "sphere", "curve", "level_set")
FIELD_KINDS = ("paper", "random")
START_KINDS = ("points", "ring", "sphere_grid", "curve", "random_ring")

#: The int fields and their least value (``dim`` must be 2 or 3, ``named_agent`` below ``n_agents``).
_INT_FIELDS: dict[str, int] = {"dim": 2, "n_agents": 1, "max_cycles": 1, "proximity_k": 0, "n_bumps": 1, "named_agent": 0}
#: The float fields and their rule (a key of :data:`_FLOAT_RULES`); ints are accepted, bools are not.
_FLOAT_FIELDS: dict[str, str] = {
    "dt": "positive",
    "v_max": "positive",
    "domain_radius": "unbounded",
    "sigma": "positive",
    "offset": "finite",
    "A0": "finite",
    "target_radius": "positive",
    "v0": "finite",
    "c0": "finite",
    "level_scale": "positive",
    "start_radius": "finite",
    "start_angle": "finite",
    "start_jitter": "non-negative",
    "sensing_radius": "unbounded",
    "min_distance": "positive",
    "w_error": "finite",
    "w_progress": "finite",
    "w_collision": "finite",
    "progress_speed": "positive",
    "progress_band": "positive",
    "noise_c": "non-negative",
    "noise_grad": "non-negative",
    "failure_rate": "non-negative",
    "message_loss": "non-negative",
    "actuation_lag": "non-negative",
}
_FLOAT_RULES: dict[str, str] = {
    "finite": "a finite number",
    "positive": "a positive finite number",
    "non-negative": "a finite number >= 0",
    "unbounded": "a positive number (inf: no limit)",
}


def is_int(value: Any) -> bool:
    """An int or numpy int, not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_real(value: Any) -> bool:
    """A real number (int, float or numpy scalar), not a bool, a string or an array."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def check_seed(seed: Any, optional: bool = True) -> int | None:
    """``seed`` as an int, or ``ValueError`` unless it is a non-negative int (numpy ints too, not
    bools) or, if ``optional``, None: the one check of every seed the package takes."""
    if seed is None and optional:
        return None
    if not (is_int(seed) and seed >= 0):
        raise ValueError(f"seed must be {'None or ' if optional else ''}a non-negative int, got {_got(seed)}")
    return int(seed)


def first_bad_point(points: np.ndarray, radius: float) -> tuple[tuple[int, ...], str] | None:
    """The first of ``points`` ``(..., dim)`` that is not finite or, if all are, the first farther
    than ``radius`` from the origin (an agent there is terminated on its first step): its index and
    ``"not finite"`` or ``"outside"``; None if every point is finite and inside. The check of every
    start the package takes (``start_points``, ``reset(positions=...)``, the ``start_positions``
    option); each caller names the offending point in its own terms."""
    finite = np.isfinite(points).all(axis=-1)
    if not finite.all():
        return tuple(int(i) for i in np.argwhere(~finite)[0]), "not finite"
    outside = np.sum(points * points, axis=-1) > radius * radius
    if outside.any():
        return tuple(int(i) for i in np.argwhere(outside)[0]), "outside"
    return None


def _got(value: Any) -> str:
    """``repr(value)``, with its type for what could pass for a number (``'5' (str)``, ``True (bool)``)."""
    return f"{value!r} ({type(value).__name__})" if isinstance(value, (str, bytes, bool)) else repr(value)


@dataclass
class WorldConfig:
    """Parameters of the world (defaults: the paper's 2D swarm of Section IV).

    Field (eqs. confunction / concfunction): ``field_kind`` ``"paper"`` (the four bumps) or
    ``"random"`` (random bumps drawn at reset); ``sigma``, ``offset``; the translation amplitude
    ``A0`` (Section IV and eq. (initsp)); or any ``field_motion`` object.

    Target: ``target`` one of ``circle``, ``sphere``, ``curve``, ``level_set``; ``target_radius``
    (``R0``), ``v0`` (expansion speed), ``c0`` and ``level_scale`` for level sets.

    Agents: ``n_agents``, ``dim``, ``dt``, ``max_cycles``, ``v_max`` (the norm of a velocity
    command is clipped to it), ``domain_radius`` (an agent farther than this from the origin is
    terminated), the start (``start``, ``start_points``, ``start_radius``, ``start_angle``,
    ``start_jitter``).

    Links: ``topology`` (``none``, ``ring``, ``grid``) and ``grid_shape``; proximity: the
    ``proximity_k`` nearest agents within ``sensing_radius``.

    Faults (:mod:`swarm_env.faults`, off by default): ``noise_c``, ``noise_grad``,
    ``failure_schedule``, ``failure_rate``, ``message_loss``, ``actuation_lag``.

    Reward weights: ``w_error``, ``w_progress``, ``w_collision``; ``min_distance`` for collisions,
    ``progress_speed`` and ``progress_band`` shape the progress term (see
    :mod:`swarm_env.rewards`).

    :meth:`validate` checks every field: ints must be ints (numpy ints too, not bools), floats
    real numbers (ints too, not bools or strings) and finite, except ``domain_radius`` and
    ``sensing_radius``, which may be ``inf`` (no boundary, unlimited range).
    """

    name: str = "custom"
    dim: int = 2
    n_agents: int = 25
    dt: float = 0.01
    max_cycles: int = 1000
    v_max: float = 50.0
    domain_radius: float = 4.0
    # field
    field_kind: str = "paper"
    sigma: float = 1.0
    offset: float = 0.75
    A0: float = 0.0
    field_motion: FieldMotion | None = None
    n_bumps: int = 4
    # target
    target: str = "circle"
    target_radius: float = 2.0
    v0: float = 0.0
    c0: float = 0.0
    level_scale: float = 2.0
    # start
    start: str = "ring"
    start_points: tuple[tuple[float, ...], ...] = ()
    start_radius: float = 0.4
    start_angle: float = 3 * math.pi / 4
    start_jitter: float = 0.0
    # links and sensing
    topology: str = "ring"
    grid_shape: tuple[int, int] | None = None
    proximity_k: int = 4
    sensing_radius: float = 0.5
    min_distance: float = 0.05
    # reward
    w_error: float = 1.0
    w_progress: float = 0.05
    w_collision: float = 1.0
    progress_speed: float = 2.0
    progress_band: float = 0.05
    # faults (swarm_env.faults), all off by default
    noise_c: float = 0.0
    noise_grad: float = 0.0
    failure_schedule: tuple[tuple[float, int], ...] = ()
    failure_rate: float = 0.0
    message_loss: float = 0.0
    actuation_lag: float = 0.0
    # the agent the paper reports on (index), if any
    named_agent: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    def __setattr__(self, name: str, value: Any) -> None:
        # every assignment is counted (``changes``), so that a world can keep what it derives from
        # the config (the step's parameters) until the config changes
        object.__setattr__(self, name, value)
        object.__setattr__(self, "_changes", self.__dict__.get("_changes", 0) + 1)

    @property
    def changes(self) -> int:
        """How many assignments this config has seen (its fields set at construction included)."""
        return self.__dict__.get("_changes", 0)

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first inconsistent parameter and what it must be."""
        self._validate_types()
        if not self.min_distance <= self.sensing_radius:
            raise ValueError(
                f"min_distance must be positive and at most sensing_radius ({self.sensing_radius}), got {self.min_distance!r}"
            )
        if not 0.0 <= self.message_loss < 1.0:
            raise ValueError(f"message_loss must be a probability in [0, 1), got {self.message_loss!r}")
        if self.target in ("sphere", "curve") and self.dim != 3:
            raise ValueError(f"target {self.target!r} lives in 3D, but dim={self.dim}")
        if self.target == "circle" and self.dim != 2:
            raise ValueError(f"target 'circle' lives in 2D, but dim={self.dim}; use 'sphere' in 3D")
        if self.target in ("circle", "sphere"):
            self._validate_expansion()
        self._validate_failure_schedule()
        self._validate_grid_shape()
        motion = self.field_motion
        if motion is not None and not (
            callable(getattr(motion, "centre_offsets", None)) and callable(getattr(motion, "frame_offset", None))
        ):
            raise ValueError(
                "field_motion must be None or a swarm_env.fields.FieldMotion (with methods "
                f"centre_offsets(t, n_bumps, dim) and frame_offset(t, dim)), got {_got(motion)}"
            )
        self._validate_start()

    def _validate_types(self) -> None:
        """Every int, float and choice field on its own: type, NaN, infinity, range."""
        for name, low in _INT_FIELDS.items():
            value = getattr(self, name)
            ok = is_int(value) and value >= low
            if name == "dim":
                ok, expected = ok and value <= 3, "2 or 3"
            elif name == "named_agent":
                ok, expected = ok and value < self.n_agents, f"an int indexing an agent (0..{self.n_agents - 1})"
            else:
                expected = "a positive int" if low == 1 else f"an int >= {low}"
            if not ok:
                raise ValueError(f"{name} must be {expected}, got {_got(value)}")
        for name, rule in _FLOAT_FIELDS.items():
            value = getattr(self, name)
            ok = is_real(value) and not math.isnan(value)
            if ok and rule != "unbounded":
                ok = math.isfinite(value)
            if ok and rule in ("positive", "unbounded"):
                ok = value > 0
            elif ok and rule == "non-negative":
                ok = value >= 0
            if not ok:
                raise ValueError(f"{name} must be {_FLOAT_RULES[rule]}, got {_got(value)}")
        for name, choices in (
            ("field_kind", FIELD_KINDS), ("target", TARGET_KINDS), ("start", START_KINDS), ("topology", TOPOLOGIES)
        ):
            value = getattr(self, name)
            if not (isinstance(value, str) and value in choices):
                raise ValueError(f"{name} must be one of {choices}, got {value!r}")

    def _validate_expansion(self) -> None:
        """The radius ``R0 + v0 t`` of a circle or sphere must stay positive for the whole episode."""
        horizon = self.max_cycles * self.dt
        if self.target_radius + self.v0 * horizon <= 0:
            raise ValueError(
                f"v0={self.v0!r} shrinks the target radius R0 + v0 t (R0 = target_radius = {self.target_radius!r}) "
                f"to zero at t = {self.target_radius / -self.v0:.6g}, before the episode ends at "
                f"t = max_cycles * dt = {horizon:.6g}; use v0 > {-self.target_radius / horizon:.6g}, "
                "a larger target_radius, or fewer max_cycles"
            )

    def _validate_failure_schedule(self) -> None:
        """``failure_schedule``: ``(time, agent)`` pairs, time finite and > 0, agent an index."""
        schedule, n = self.failure_schedule, self.n_agents
        if not isinstance(schedule, (tuple, list)):
            raise ValueError(f"failure_schedule must be a tuple of (time, agent) pairs, got {_got(schedule)}")
        for k, entry in enumerate(schedule):
            if not (isinstance(entry, (tuple, list)) and len(entry) == 2):
                raise ValueError(f"failure_schedule entry {k} must be a (time, agent) pair, got {entry!r}")
            time, agent = entry
            # time 0 would never fire: an agent fails in the first step that reaches its time
            if not (is_real(time) and math.isfinite(time) and time > 0):
                raise ValueError(
                    f"failure_schedule entry {k}: the time must be a finite number > 0 (the first step "
                    f"ends at t = dt), got {_got(time)}"
                )
            if not (is_int(agent) and 0 <= agent < n):
                raise ValueError(
                    f"failure_schedule entry {k}: the agent must be an int index 0..{n - 1}, got {_got(agent)}"
                )

    def _validate_grid_shape(self) -> None:
        """``grid_shape``: None or ``(ns, nr)`` positive ints, with ``ns * nr == n_agents`` where used."""
        shape = self.grid_shape
        if shape is not None and not (
            isinstance(shape, (tuple, list)) and len(shape) == 2 and all(is_int(s) and s >= 1 for s in shape)
        ):
            raise ValueError(f"grid_shape must be None or a pair (ns, nr) of positive ints, got {_got(shape)}")
        for what, used in (("topology 'grid'", self.topology == "grid"), ("start 'sphere_grid'", self.start == "sphere_grid")):
            if used and (shape is None or shape[0] * shape[1] != self.n_agents):
                raise ValueError(
                    f"{what} needs grid_shape=(ns, nr) with ns * nr == n_agents ({self.n_agents}), got {shape}"
                )

    def _validate_start(self) -> None:
        """The start: its dimension, and every agent inside ``domain_radius`` (or it leaves at once)."""
        if self.start in ("sphere_grid", "curve") and self.dim != 3:
            raise ValueError(f"start {self.start!r} lives in 3D, but dim={self.dim}")
        if self.start in ("ring", "sphere_grid", "curve") and abs(self.start_radius) > self.domain_radius:
            raise ValueError(
                f"start_radius ({self.start_radius!r}) must be at most domain_radius ({self.domain_radius!r}): "
                "a start outside the domain terminates every agent on the first step"
            )
        if self.start != "points":
            return
        points, n, dim = self.start_points, self.n_agents, self.dim
        if not (
            isinstance(points, (tuple, list, np.ndarray))
            and len(points) == n
            and all(isinstance(p, (tuple, list, np.ndarray)) and len(p) == dim for p in points)
        ):
            raise ValueError(f"start='points' needs {n} start_points of length {dim}, got {points!r}")
        for i, p in enumerate(points):
            if not all(is_real(x) for x in p):
                raise ValueError(f"start_points must be finite numbers; point {i} is {p!r}")
        bad = first_bad_point(np.asarray(points, dtype=float), self.domain_radius)
        if bad is not None:
            (i,), why = bad
            p = points[i]
            if why == "not finite":
                raise ValueError(f"start_points must be finite numbers; point {i} is {p!r}")
            raise ValueError(
                f"start_points must lie within domain_radius ({self.domain_radius!r}) of the origin; point {i} "
                f"{tuple(p)!r} is at distance {math.hypot(*p):.6g}, so agent {i} would be terminated on the first step"
            )


CONFIG_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(WorldConfig) if f.name != "extra")
