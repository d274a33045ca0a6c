"""The configuration of one world: every parameter a scenario sets, with the paper's names.

A :class:`WorldConfig` is plain data. :mod:`swarm_env.scenarios` holds the named presets; any
field can be overridden by keyword there, and an unknown keyword is an error listing these fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from swarm_env.fields import FieldMotion
from swarm_env.topology import TOPOLOGIES

TARGET_KINDS = ("circle", "sphere", "curve", "level_set")
FIELD_KINDS = ("paper", "random")
START_KINDS = ("points", "ring", "sphere_grid", "curve", "random_ring")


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

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first inconsistent parameter."""
        checks = [
            (self.dim in (2, 3), f"dim must be 2 or 3, got {self.dim}"),
            (isinstance(self.n_agents, int) and self.n_agents >= 1, f"n_agents must be a positive int, got {self.n_agents!r}"),
            (math.isfinite(self.dt) and self.dt > 0, f"dt must be a positive finite number, got {self.dt!r}"),
            (isinstance(self.max_cycles, int) and self.max_cycles >= 1, f"max_cycles must be a positive int, got {self.max_cycles!r}"),
            (self.v_max > 0, f"v_max must be positive, got {self.v_max!r}"),
            (self.domain_radius > 0, f"domain_radius must be positive, got {self.domain_radius!r}"),
            (self.field_kind in FIELD_KINDS, f"field_kind must be one of {FIELD_KINDS}, got {self.field_kind!r}"),
            (self.target in TARGET_KINDS, f"target must be one of {TARGET_KINDS}, got {self.target!r}"),
            (self.start in START_KINDS, f"start must be one of {START_KINDS}, got {self.start!r}"),
            (self.topology in TOPOLOGIES, f"topology must be one of {TOPOLOGIES}, got {self.topology!r}"),
            (self.sigma > 0, f"sigma must be positive, got {self.sigma!r}"),
            (self.target_radius > 0, f"target_radius must be positive, got {self.target_radius!r}"),
            (self.proximity_k >= 0, f"proximity_k must be >= 0, got {self.proximity_k!r}"),
            (self.sensing_radius > 0, f"sensing_radius must be positive, got {self.sensing_radius!r}"),
            (
                0 < self.min_distance <= self.sensing_radius,
                f"min_distance must be positive and at most sensing_radius ({self.sensing_radius}), got {self.min_distance!r}",
            ),
            (0 <= self.named_agent < self.n_agents, f"named_agent must index an agent (0..{self.n_agents - 1}), got {self.named_agent}"),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(message)
        for name in ("noise_c", "noise_grad", "failure_rate", "actuation_lag"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        if not (0.0 <= self.message_loss < 1.0):
            raise ValueError(f"message_loss must be a probability in [0, 1), got {self.message_loss!r}")
        for entry in self.failure_schedule:
            if len(entry) != 2 or not (0 <= int(entry[1]) < self.n_agents) or not entry[0] >= 0:
                raise ValueError(
                    f"failure_schedule entries must be (time >= 0, agent index < {self.n_agents}), got {entry!r}"
                )
        if self.target in ("sphere", "curve") and self.dim != 3:
            raise ValueError(f"target {self.target!r} lives in 3D, but dim={self.dim}")
        if self.target == "circle" and self.dim != 2:
            raise ValueError(f"target 'circle' lives in 2D, but dim={self.dim}; use 'sphere' in 3D")
        if self.topology == "grid":
            if self.grid_shape is None or self.grid_shape[0] * self.grid_shape[1] != self.n_agents:
                raise ValueError(
                    f"topology 'grid' needs grid_shape=(ns, nr) with ns * nr == n_agents ({self.n_agents}), "
                    f"got {self.grid_shape}"
                )
        if self.start == "points" and (
            len(self.start_points) != self.n_agents or any(len(p) != self.dim for p in self.start_points)
        ):
            raise ValueError(
                f"start='points' needs {self.n_agents} start_points of length {self.dim}, got {self.start_points!r}"
            )


CONFIG_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(WorldConfig) if f.name != "extra")
