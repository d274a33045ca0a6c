"""Start parts: where the agents are at a reset (Jumanji's "generator" of initial states).

| kind | positions |
| --- | --- |
| ``points`` | ``start_points`` as given |
| ``ring`` | ``N`` agents evenly on a circle of ``start_radius``, agent 0 at ``start_angle`` (2D; ``z = 0`` in 3D) |
| ``sphere_grid`` | the periodic ``ns x nr`` grid ``start_radius (cos a cos b, cos a sin b, sin a)``, ``a = 2 pi s/ns``, ``b = 2 pi r/nr`` (3D) |
| ``curve`` | ``N`` agents on the curve of eq. (exquisite) scaled to ``start_radius``, at ``phi = 2 pi (i + 1/4) / N`` (3D) |
| ``random_ring`` | a ring of ``start_radius`` around the field's peak (the highest bump, a carried blob's centre), rotated at random |

Every kind takes ``start_jitter``: Gaussian noise of that standard deviation, drawn from the
world's generator.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

import numpy as np

from swarm_env.checks import first_bad_point, is_real
from swarm_env.fields import BumpField
from swarm_env.parts.base import Need, Part, param
from swarm_env.targets import viviani_curve


@dataclasses.dataclass(frozen=True)
class StartPart(Part):
    """The base of start kinds."""

    family: ClassVar[str] = "start"
    selector: ClassVar[str | None] = "start"

    start_jitter: float = param(0.0, "non-negative")

    def base_positions(self, scenario: Any, field: BumpField, rng: np.random.Generator, envs: np.ndarray) -> np.ndarray:
        """Positions ``(len(envs), N, dim)`` before the jitter."""
        raise NotImplementedError

    def positions(self, scenario: Any, field: BumpField, rng: np.random.Generator, envs: np.ndarray) -> np.ndarray:
        """Start positions ``(len(envs), N, dim)``, jitter included."""
        base = self.base_positions(scenario, field, rng, envs)
        if self.start_jitter > 0:
            base = base + rng.normal(0.0, self.start_jitter, base.shape)
        return base


@dataclasses.dataclass(frozen=True)
class _RadialStart(StartPart):
    """A start of a given radius, which must lie inside the domain."""

    start_radius: float = param(0.4, "finite")

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        domain = scenario.agents.domain_radius
        if abs(self.start_radius) > domain:
            raise ValueError(
                f"start_radius ({self.start_radius!r}) must be at most domain_radius ({domain!r}): "
                "a start outside the domain terminates every agent on the first step"
            )


@dataclasses.dataclass(frozen=True)
class PointsStart(StartPart):
    """Each agent at its own point."""

    kind: ClassVar[str] = "points"

    start_points: tuple[tuple[float, ...], ...] = param(())

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        points, n, dim = self.start_points, scenario.agents.n_agents, scenario.agents.dim
        if not (
            isinstance(points, (tuple, list, np.ndarray))
            and len(points) == n
            and all(isinstance(p, (tuple, list, np.ndarray)) and len(p) == dim for p in points)
        ):
            raise ValueError(f"start='points' needs {n} start_points of length {dim}, got {points!r}")
        for i, p in enumerate(points):
            if not all(is_real(x) for x in p):
                raise ValueError(f"start_points must be finite numbers; point {i} is {p!r}")
        domain = scenario.agents.domain_radius
        bad = first_bad_point(np.asarray(points, dtype=float), domain)
        if bad is not None:
            (i,), why = bad
            p = points[i]
            if why == "not finite":
                raise ValueError(f"start_points must be finite numbers; point {i} is {p!r}")
            raise ValueError(
                f"start_points must lie within domain_radius ({domain!r}) of the origin; point {i} "
                f"{tuple(p)!r} is at distance {math.hypot(*p):.6g}, so agent {i} would be terminated on the first step"
            )

    def base_positions(self, scenario, field, rng, envs):
        n, dim = scenario.agents.n_agents, scenario.agents.dim
        return np.broadcast_to(np.asarray(self.start_points, dtype=float), (envs.size, n, dim)).copy()


@dataclasses.dataclass(frozen=True)
class RingStart(_RadialStart):
    """Evenly on a circle of ``start_radius``, agent 0 at ``start_angle`` (Section IV's ring of
    radius 0.4; agent 0 at 3 pi/4 is the agent of Fig. 7)."""

    kind: ClassVar[str] = "ring"

    start_angle: float = param(3 * math.pi / 4, "finite")

    def base_positions(self, scenario, field, rng, envs):
        n, dim = scenario.agents.n_agents, scenario.agents.dim
        angle = self.start_angle + 2 * np.pi * np.arange(n) / n
        ring = self.start_radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        if dim == 3:
            ring = np.concatenate([ring, np.zeros((n, 1))], axis=-1)
        return np.broadcast_to(ring, (envs.size, n, dim)).copy()


@dataclasses.dataclass(frozen=True)
class SphereGridStart(_RadialStart):
    """The periodic ``grid_shape = (ns, nr)`` grid on a sphere of ``start_radius``."""

    kind: ClassVar[str] = "sphere_grid"
    dims: ClassVar[tuple[int, ...]] = (3,)

    grid_shape: tuple[int, int] | None = param(None, "grid")

    def base_positions(self, scenario, field, rng, envs):
        n, dim = scenario.agents.n_agents, scenario.agents.dim
        ns, nr = self.grid_shape  # validated
        a = 2 * np.pi * np.arange(ns) / ns
        b = 2 * np.pi * np.arange(nr) / nr
        aa, bb = np.meshgrid(a, b, indexing="ij")
        pts = np.stack([np.cos(aa) * np.cos(bb), np.cos(aa) * np.sin(bb), np.sin(aa)], axis=-1)
        return np.broadcast_to(self.start_radius * pts.reshape(n, 3), (envs.size, n, dim)).copy()


@dataclasses.dataclass(frozen=True)
class CurveStart(_RadialStart):
    """On the curve of eq. (exquisite) scaled to ``start_radius``."""

    kind: ClassVar[str] = "curve"
    dims: ClassVar[tuple[int, ...]] = (3,)

    def base_positions(self, scenario, field, rng, envs):
        n, dim = scenario.agents.n_agents, scenario.agents.dim
        # a quarter-spacing phase: the curve crosses itself at phi = 0 and pi (Viviani's figure
        # eight), and agents i and i + n/2 would otherwise start on the same point
        phi = 2 * np.pi * (np.arange(n) + 0.25) / n
        return np.broadcast_to(self.start_radius * viviani_curve(phi)[0], (envs.size, n, dim)).copy()


@dataclasses.dataclass(frozen=True)
class RandomRingStart(StartPart):
    """A ring of ``start_radius`` around the field's peak, rotated at random (for random fields):
    the tallest bump of a bump field, the first blob's centre of a carried one
    (:meth:`~swarm_env.parts.field.FieldPart.peak`)."""

    kind: ClassVar[str] = "random_ring"
    needs: ClassVar[tuple[Need, ...]] = (Need("field", "peak", "a field with a peak to start around"),)

    start_radius: float = param(0.3, "finite")

    def base_positions(self, scenario, field, rng, envs):
        count, n, dim = envs.size, scenario.agents.n_agents, scenario.agents.dim
        peak = scenario.field.peak(field, envs)
        angle = rng.uniform(0, 2 * np.pi, (count, 1)) + 2 * np.pi * np.arange(n) / n
        ring = self.start_radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        if dim == 3:
            ring = np.concatenate([ring, np.zeros((count, n, 1))], axis=-1)
        return peak[:, None, :] + ring
