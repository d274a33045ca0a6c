"""A ring re-formed every step from what each agent senses, so that the snake can follow a
boundary that splits (topology ``sensed``).

The paper's ring links agent ``i`` to ``i-2, i-1, i+1, i+2`` for good: on a boundary that pinches
into two loops, a fixed ring keeps pulling agents across the gap. Here each agent takes its
direction of travel, the tangent ``tau = perp(grad C) / |grad C|`` of the paper's law, from its own
sensed gradient. Its ``i+1`` is the nearest agent ahead of it (``(x_j - x_i) . tau_i > 0``) and
its ``i-1`` the nearest behind (``< 0``), among the living agents within ``link_radius`` (what it
can hear) that travel the same way (``tau_i . tau_j > 0``, from what ``j`` senses), or, if none on
that side does, among all it hears there. Its ``i+2`` is its ``i+1``'s own ``i+1`` (and ``i-2``
its ``i-1``'s ``i-1``), as on the ring, if ``i`` hears it.
The slots keep the ring's order, so every law that reads the ring's blocks runs on it unchanged.
A slot with nobody there is masked out (its index is the agent itself, as on the ring).

Why the same-way rule: across a gap between two parts of a level set (two loops after a pinch,
or the two sides of a thin filament) the gradients point away from the gap on both sides (or
both towards it), so the two sides travel opposite ways. Without the rule, at a pinch the nearest
agent "ahead" is often the one straight across the gap, and the ring keeps spanning it. On a
loop every agent has someone ahead travelling its way (its successor, while the tangent turns
less than a right angle between neighbours); only the end of a chain has not, e.g. at a gap left
by failed agents that spans more than a quarter of a circle, and there the fallback closes the
ring across the gap (without it the chain's ends stay open and the elastic force pulls the
swarm together, measured on ``paper_2d_swarm_failures``). Why two hops through the neighbour:
the second-nearest agent ahead of ``i`` can lie on another loop that
travels the same way (the tops of two loops side by side), farther than ``i``'s own ``i+2`` only
by a little; the neighbour's neighbour stays on the loop whenever one hop does. An agent whose
sensed gradient is zero has no tangent and no links of its own (others may link to it).

The world re-forms the links after every step from the sensed gradient at the new positions
(:class:`swarm_env.world.World`, both schedules); the lossy-link buffer follows each link's
source agent from slot to slot. The cost is ``O(N^2)`` per env, in numpy.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np

from swarm_env.geometry import perp
from swarm_env.parts.base import param
from swarm_env.parts.topology import TopologyPart


@dataclasses.dataclass(frozen=True)
class SensedRing(TopologyPart):
    """The ring's four slots re-formed each step from sensed tangents (module docstring).
    ``link_radius``: how far an agent hears (default: no limit, as the fixed ring)."""

    kind: ClassVar[str] = "sensed"
    dims: ClassVar[tuple[int, ...]] = (2,)
    n_links: ClassVar[int] = 4
    drawn_slots: ClassVar[tuple[int, ...]] = (2,)
    dynamic: ClassVar[bool] = True

    link_radius: float = param(float("inf"), "unbounded")

    def sensed_links(self, positions: np.ndarray, alive: np.ndarray, grad_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Link indices and mask ``(E, N, 4)`` from ``positions``, ``alive`` and the sensed
        ``grad_c`` (the slots ``behind 2, behind 1, ahead 1, ahead 2``); ties go to the lower
        index."""
        e, n, _ = positions.shape
        norm = np.linalg.norm(grad_c, axis=-1, keepdims=True)
        tangent = np.where(norm > 0, perp(grad_c) / np.where(norm > 0, norm, 1.0), 0.0)
        rel = positions[:, None, :, :] - positions[:, :, None, :]  # (E, i, j, 2): x_j - x_i
        dist = np.linalg.norm(rel, axis=-1)
        along = np.einsum("eijd,eid->eij", rel, tangent)
        same_way = np.einsum("eid,ejd->eij", tangent, tangent) > 0
        has_tangent = (norm[..., 0] > 0)[:, :, None]
        hear = alive[:, None, :] & alive[:, :, None] & has_tangent & (dist <= self.link_radius)
        hear &= ~np.eye(n, dtype=bool)[None]
        self_idx = np.broadcast_to(np.arange(n), (e, n))
        idx = np.broadcast_to(self_idx[..., None], (e, n, 4)).copy()
        mask = np.zeros((e, n, 4), dtype=bool)
        for side, one, two in ((along > 0, 2, 3), (along < 0, 1, 0)):
            d = np.where(hear & side & same_way, dist, np.inf)
            alone = ~(d < np.inf).any(axis=-1, keepdims=True)  # the end of a chain: anyone on that side
            d = np.where(alone, np.where(hear & side, dist, np.inf), d)
            nearest = np.argmin(d, axis=-1)  # the first of equal distances: the lower index
            found = np.take_along_axis(d, nearest[..., None], axis=-1)[..., 0] < np.inf
            first = np.where(found, nearest, self_idx)
            # two hops: the one-hop neighbour's own one-hop neighbour on that side, if i hears it
            second = np.take_along_axis(first, first, axis=-1)
            heard = np.take_along_axis(dist, second[..., None], axis=-1)[..., 0] <= self.link_radius
            ok = found & np.take_along_axis(found, first, axis=-1) & (second != self_idx) & heard
            idx[..., one], mask[..., one] = first, found
            idx[..., two], mask[..., two] = np.where(ok, second, self_idx), ok
        return idx, mask

    def links(self, alive: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise TypeError(
            "topology 'sensed' forms its links from positions and sensed gradients: call "
            "sensed_links(positions, alive, grad_c) (the world does, every step)"
        )
