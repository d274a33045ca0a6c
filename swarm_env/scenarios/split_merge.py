"""Past the paper (its Section VI's other next step, boundaries of complex topology): two bumps
that move apart until the level set pinches into two loops, then come back until they merge."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from swarm_env.fields import BumpField
from swarm_env.parts import Agents, LevelSetTarget, Proximity, RingStart
from swarm_env.parts.base import param
from swarm_env.parts.field import FieldPart, tallest_bump
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario


@dataclasses.dataclass(frozen=True)
class SplitMotion:
    """Bump 0 at ``(-s(t), 0)``, bump 1 at ``(s(t), 0)``, ``s(t) = s_min + (s_max - s_min)
    (1 - cos(2 pi t / period)) / 2``: together at ``t = 0``, farthest apart at ``period / 2``."""

    s_min: float
    s_max: float
    period: float

    def separation(self, t: np.ndarray) -> np.ndarray:
        return self.s_min + (self.s_max - self.s_min) * 0.5 * (1.0 - np.cos(2 * math.pi * t / self.period))

    def centre_offsets(self, t: np.ndarray, n_bumps: int, dim: int) -> np.ndarray:
        s = self.separation(t)
        out = np.zeros((t.shape[0], n_bumps, dim))
        out[:, 0, 0], out[:, 1, 0] = -s, s
        return out

    def frame_offset(self, t: np.ndarray, dim: int) -> np.ndarray:
        return np.zeros((t.shape[0], dim))


@dataclasses.dataclass(frozen=True)
class SplittingBumps(FieldPart):
    """Two unit bumps of width ``sigma`` (the paper's eq. (confunction) with two bumps), moving
    by :class:`SplitMotion`. With ``offset = 0.75`` the set ``F > 0.75`` holds one loop while the
    midpoint value ``2 exp(-s^2 / sigma^2)`` exceeds 0.75, i.e. ``s < sigma sqrt(ln(8/3))`` (0.99
    for ``sigma = 1``), and two beyond."""

    kind: ClassVar[str] = "splitting"
    dims: ClassVar[tuple[int, ...]] = (2,)
    provides: ClassVar[frozenset[str]] = frozenset({"bumps", "peak"})

    sigma: float = param(1.0, "positive")
    s_min: float = param(0.6, "non-negative")
    s_max: float = param(1.6, "positive")
    period: float = param(10.0, "positive")

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        if not self.s_min < self.s_max:
            raise ValueError(f"s_min must be below s_max ({self.s_max!r}), got {self.s_min!r}")

    def build(self, scenario: Any, num_envs: int) -> BumpField:
        return BumpField(
            centres=np.zeros((num_envs, 2, 2)), sigma=np.full((num_envs, 2), self.sigma),
            weights=np.ones((num_envs, 2)), offset=self.offset, motion=SplitMotion(self.s_min, self.s_max, self.period),
        )

    def peak(self, field: BumpField, envs: np.ndarray) -> np.ndarray:
        """The centre of the taller bump at ``t = 0`` (:func:`~swarm_env.parts.field.tallest_bump`)."""
        return tallest_bump(field, envs)

    def pinch_separation(self) -> float:
        """The half-separation at which the level set ``F = offset`` pinches: ``2 exp(-s^2/sigma^2)
        = offset``."""
        return self.sigma * math.sqrt(math.log(2.0 / self.offset))


@register_scenario
def split_merge_2d() -> Scenario:
    """Not in the paper: two bumps move apart until C = 0 pinches into two loops (at t = 2.15),
    then come back and merge (at t = 7.85), with period 10; 25 agents start on a ring of radius
    0.4 between them. Relative error over a scale of 1 (each loop's radius is about 1.2)."""
    return Scenario(
        name="split_merge_2d",
        agents=Agents(max_cycles=2000, domain_radius=5.0),
        field=SplittingBumps(),
        target=LevelSetTarget(c0=0.0, level_scale=1.0, metric_box=(-3.2, 3.2, -2.0, 2.0), metric_grid=128),
        start=RingStart(start_angle=0.0),
        sensing=Proximity(),
    )
