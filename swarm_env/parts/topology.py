"""Topology parts: who talks to whom (the links of the snake laws; :mod:`swarm_env.topology`
computes them).

| kind | links per agent | blocks |
| --- | --- | --- |
| ``none`` | 0 | none |
| ``ring`` | 4: ``i-2, i-1, i+1, i+2`` | ``link_rel`` (``4 dim``), ``link_C``, ``link_mask`` (4 each) |
| ``grid`` | 12 on the periodic ``grid_shape`` grid | the same with 12 links |
| ``sensed`` | 4 in the ring's slots, re-formed every step from sensed tangents (:mod:`swarm_env.parts.sensed`) | as ``ring`` |

A ``dynamic`` kind re-forms its links every step from what the agents sense
(:meth:`TopologyPart.sensed_links`); the fixed kinds rebuild theirs only when agents leave.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from swarm_env.parts.base import Part, param
from swarm_env.topology import grid_links, link_mask, ring_links


@dataclasses.dataclass(frozen=True)
class TopologyPart(Part):
    """The base of topology kinds: ``n_links`` slots per agent, and the lines a drawing shows (the
    one-hop links, each once)."""

    family: ClassVar[str] = "topology"
    selector: ClassVar[str | None] = "topology"
    n_links: ClassVar[int] = 0
    drawn_slots: ClassVar[tuple[int, ...]] = ()
    #: True: the world re-forms the links every step by :meth:`sensed_links`, not by :meth:`links`.
    dynamic: ClassVar[bool] = False

    def link_indices(self, alive: np.ndarray) -> np.ndarray:
        """Link indices ``(E, N, n_links)``."""
        e, n = alive.shape
        return np.zeros((e, n, 0), dtype=np.int64)

    def links(self, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link indices ``(E, N, L)`` and their validity mask (a link to itself or to a dead agent
        is invalid)."""
        if self.n_links == 0:
            e, n = alive.shape
            return np.zeros((e, n, 0), dtype=np.int64), np.zeros((e, n, 0), dtype=bool)
        idx = self.link_indices(alive)
        return idx, link_mask(idx, alive)

    def sensed_links(self, positions: np.ndarray, alive: np.ndarray, grad_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A dynamic kind's links ``(E, N, n_links)`` and mask from the positions, who is alive
        and the sensed ``grad_c``; a fixed kind's are :meth:`links`."""
        return self.links(alive)

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        links, dim = self.n_links, scenario.agents.dim
        return [("link_rel", links * dim), ("link_C", links), ("link_mask", links)] if links else []

    def draw(self, ax: Any, world: Any, e: int, extent: float = 2.0) -> None:
        if world.sensing is None:
            return
        pos, alive = world.positions[e], world.alive[e]
        for slot in self.drawn_slots:
            j = world.sensing.link_idx[e, :, slot]
            ok = world.sensing.link_mask[e, :, slot] & alive
            for i in np.flatnonzero(ok):
                seg = np.stack([pos[i], pos[j[i]]])
                ax.plot(*seg.T, color="tab:blue", lw=0.6, alpha=0.6)


@dataclasses.dataclass(frozen=True)
class NoLinks(TopologyPart):
    """No links: agents act alone (eq. (1))."""

    kind: ClassVar[str] = "none"


@dataclasses.dataclass(frozen=True)
class RingLinks(TopologyPart):
    """The ring of eq. (eqdisc2) and the 3D curve: the living ``i-2, i-1, i+1, i+2``."""

    kind: ClassVar[str] = "ring"
    n_links: ClassVar[int] = 4
    drawn_slots: ClassVar[tuple[int, ...]] = (2,)

    def link_indices(self, alive: np.ndarray) -> np.ndarray:
        return ring_links(alive)


@dataclasses.dataclass(frozen=True)
class GridLinks(TopologyPart):
    """The periodic ``grid_shape = (ns, nr)`` grid of eq. (ELtemp): two hops each way along ``s``
    and ``r``, and the four diagonals of the mixed ``v_ssrr`` term."""

    kind: ClassVar[str] = "grid"
    n_links: ClassVar[int] = 12
    drawn_slots: ClassVar[tuple[int, ...]] = (2, 6)

    grid_shape: tuple[int, int] | None = param(None, "grid")

    def link_indices(self, alive: np.ndarray) -> np.ndarray:
        return grid_links(alive, self.grid_shape)
