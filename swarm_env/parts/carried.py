"""A field carried by a flow (:mod:`swarm_env.puffs`), and the start around its blob.

| part | kind | parameters |
| --- | --- | --- |
| :class:`CarriedField` | field ``carried`` | ``flow`` (default the double gyre), ``blobs`` ``((x, y, radius), ...)`` released at ``t = 0``, or ``random_blobs`` drawn per reset; ``puff_spacing``, ``diffusivity``, ``observe_flow`` |
| :class:`BlobStart` | start ``blob`` | a ring of ``start_radius`` around the first blob's centre (needs the carried field's blobs) |

Past the gyre scenarios: ``random_ring`` starts around the first blob's centre too (the field's
``peak``), and a prescribed target (``circle``, ``ellipse``) is taken in the field's fixed frame,
which a carried field never moves.

With ``observe_flow=True`` each agent also observes the flow velocity where it is
(``flow_velocity``, 2 values): the robots of the gyre experiments sense the flow. The agents
themselves are not carried: their action is their velocity over the ground.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from swarm_env.checks import got, is_real
from swarm_env.flows import DoubleGyre, Flow
from swarm_env.parts.base import Need, param
from swarm_env.parts.field import FieldPart
from swarm_env.parts.start import StartPart
from swarm_env.puffs import PuffField, disk_of_puffs

#: The height of a blob's interior, ``F`` there (the paper's bumps reach about 1.5 where two meet).
BLOB_PEAK = 1.5


@dataclasses.dataclass(frozen=True)
class CarriedField(FieldPart):
    """Blobs of concentration released into a flow and carried by it (2D).

    Each blob of radius ``r`` is a disk of puffs on a hexagonal lattice of ``puff_spacing``, each
    puff as wide as the spacing and as high as makes the interior ``F`` about :data:`BLOB_PEAK`;
    with ``offset = 0.75`` the level set ``C = 0`` is the blob's edge. ``random_blobs = n > 0``
    draws ``n`` blobs per reset (centres uniform in ``[0.3, 1.7] x [0.25, 0.75]``, radii in
    ``[0.15, 0.3]``) instead of ``blobs``.
    """

    kind: ClassVar[str] = "carried"
    dims: ClassVar[tuple[int, ...]] = (2,)
    provides: ClassVar[frozenset[str]] = frozenset({"peak", "blobs"})

    flow: Flow = param(DoubleGyre())
    blobs: tuple[tuple[float, float, float], ...] = param(((0.7, 0.5, 0.25),))
    random_blobs: int = param(0, "int>=0")
    # 0.08 (37 puffs for the default blob; it was 0.06, 61 puffs): against the exact material line
    # (the blob's edge advected point by point, tests/test_flows.py) the edge is no farther off at
    # 0.08 than at 0.06 on the three blobs measured, up to t = 6 (docs/guides/beyond.md, "What is exact")
    puff_spacing: float = param(0.08, "positive")
    diffusivity: float = param(0.0, "non-negative")
    observe_flow: bool = param(False)

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        if not (callable(getattr(self.flow, "velocity", None)) and callable(getattr(self.flow, "velocity_gradient", None))):
            raise ValueError(f"flow must be a swarm_env.flows.Flow (velocity and velocity_gradient), got {got(self.flow)}")
        if not isinstance(self.observe_flow, bool):
            raise ValueError(f"observe_flow must be True or False, got {got(self.observe_flow)}")
        # checked with random_blobs too: build reads the first blob's centre either way
        triples = isinstance(self.blobs, (tuple, list)) and all(
            isinstance(b, (tuple, list)) and len(b) == 3 and all(is_real(v) and np.isfinite(v) for v in b) and b[2] > 0
            for b in self.blobs)
        if not triples or (self.random_blobs == 0 and not self.blobs):
            raise ValueError(f"blobs must be one or more (x, y, radius) triples with radius > 0 (or none with random_blobs > 0), "
                             f"got {got(self.blobs)}")

    def _puffs(self, blobs) -> np.ndarray:
        return np.concatenate([disk_of_puffs((x, y), r, self.puff_spacing) for x, y, r in blobs])

    def _capacity(self) -> int:
        """Puffs per env: the fixed blobs' count, or room for the largest random draw."""
        if self.random_blobs == 0:
            return len(self._puffs(self.blobs))
        return self.random_blobs * len(disk_of_puffs((0.0, 0.0), 0.3, self.puff_spacing))

    def _height(self) -> float:
        cell = np.sqrt(3) / 2 * self.puff_spacing**2
        return BLOB_PEAK * cell / (np.pi * self.puff_spacing**2)

    def build(self, scenario: Any, num_envs: int) -> PuffField:
        m = self._capacity()
        centres = np.zeros((num_envs, m, 2))
        weights = np.zeros((num_envs, m))
        if self.random_blobs == 0:
            centres[:] = self._puffs(self.blobs)
            weights[:] = self._height()
        shapes = np.broadcast_to(self.puff_spacing**2 * np.eye(2), (num_envs, m, 2, 2)).copy()
        # random blobs are drawn (and their centres set) at each reset
        first = self.blobs[0][:2] if self.blobs else (0.0, 0.0)
        return PuffField(centres, shapes, weights, self.flow, self.offset, self.diffusivity,
                         blob_centres=np.tile(np.asarray(first, dtype=float), (num_envs, 1)),
                         shared=self.random_blobs == 0)

    def resample(self, field: PuffField, rng: np.random.Generator, envs: np.ndarray) -> None:
        if self.random_blobs > 0:
            for e in envs:
                xy = rng.uniform((0.3, 0.25), (1.7, 0.75), (self.random_blobs, 2))
                radius = rng.uniform(0.15, 0.3, self.random_blobs)
                puffs = self._puffs([(x, y, r) for (x, y), r in zip(xy, radius)])
                field.centres0[e] = 0.0
                field.weights0[e] = 0.0
                field.centres0[e, : len(puffs)] = puffs
                field.weights0[e, : len(puffs)] = self._height()
                field.blob_centres[e] = xy[0]
        field.restart(envs)

    def peak(self, field: PuffField, envs: np.ndarray) -> np.ndarray:
        """The first blob's centre (inside it ``F`` is about :data:`BLOB_PEAK` throughout)."""
        return field.blob_centres[envs]

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        return [("flow_velocity", 2)] if self.observe_flow else []

    def observe(self, world: Any) -> dict[str, np.ndarray]:
        return {"flow_velocity": self.flow.velocity(world.positions, world.t)} if self.observe_flow else {}


@dataclasses.dataclass(frozen=True)
class BlobStart(StartPart):
    """``N`` agents evenly on a circle of ``start_radius`` around the first blob's centre (inside
    the blob: they must find its edge), agent 0 at ``start_angle``."""

    kind: ClassVar[str] = "blob"
    dims: ClassVar[tuple[int, ...]] = (2,)
    # a field without blobs has nothing to start inside; random_ring starts around any peak
    needs: ClassVar[tuple[Need, ...]] = (Need("field", "blobs", "a field of released blobs"),)

    start_radius: float = param(0.1, "finite")
    start_angle: float = param(0.0, "finite")

    def base_positions(self, scenario: Any, field: Any, rng: np.random.Generator, envs: np.ndarray) -> np.ndarray:
        n = scenario.agents.n_agents
        angle = self.start_angle + 2 * np.pi * np.arange(n) / n
        ring = self.start_radius * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        return field.blob_centres[envs][:, None, :] + ring[None]
