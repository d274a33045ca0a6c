"""The per-agent observation: what one vehicle senses and hears, with no absolute position.

| name | size | meaning |
| --- | --- | --- |
| ``C`` | 1 | concentration at the agent |
| ``grad_C`` | dim | its gradient |
| ``C0`` | 1 | target level at the agent's position |
| ``grad_C0`` | dim | its gradient |
| ``link_rel`` | L * dim | position of each linked agent relative to this one (ring: ``i-2, i-1, i+1, i+2``; grid: see :mod:`swarm_env.topology`) |
| ``link_C`` | L | ``C`` sensed by each linked agent |
| ``link_mask`` | L | 1 where the link is live |
| ``curve_offset`` | dim | (curve targets only) vector to the nearest point of the target curve |
| ``curve_tangent`` | dim | (curve targets only) unit tangent of the curve there |
| ``proximity_rel`` | k * dim | relative positions of the ``k`` nearest agents within the sensing radius, nearest first |
| ``proximity_mask`` | k | 1 where that slot holds an agent |

Masked slots are zero. The layout of an env is ``env.obs_layout``: a dict from these names to
slices of the flat float32 vector, so a policy reads ``obs[..., layout["grad_C"]]``.

The curve fields follow the paper's assumption that "each agent has the position of the boundary"
(Section I): a point on the unit sphere is not enough to say where a curve on it lies.
"""

from __future__ import annotations

import numpy as np

from swarm_env.topology import n_links


def observation_layout(dim: int, topology: str, proximity_k: int, curve: bool) -> dict[str, slice]:
    """Name -> slice of the flat observation, in the order of the module table."""
    links = n_links(topology)
    sizes = [("C", 1), ("grad_C", dim), ("C0", 1), ("grad_C0", dim)]
    if links:
        sizes += [("link_rel", links * dim), ("link_C", links), ("link_mask", links)]
    if curve:
        sizes += [("curve_offset", dim), ("curve_tangent", dim)]
    if proximity_k:
        sizes += [("proximity_rel", proximity_k * dim), ("proximity_mask", proximity_k)]
    layout: dict[str, slice] = {}
    start = 0
    for name, size in sizes:
        layout[name] = slice(start, start + size)
        start += size
    return layout


def layout_size(layout: dict[str, slice]) -> int:
    return max(s.stop for s in layout.values())


def gather(values: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``values[e, idx[e, i, l]]`` for ``values`` shaped ``(E, N, ...)`` and ``idx`` ``(E, N, L)``."""
    e = values.shape[0]
    return values[np.arange(e)[:, None, None], idx]


def build_observation(
    layout: dict[str, slice],
    *,
    positions: np.ndarray,
    alive: np.ndarray,
    c: np.ndarray,
    grad_c: np.ndarray,
    c0: np.ndarray,
    grad_c0: np.ndarray,
    link_idx: np.ndarray,
    link_mask: np.ndarray,
    prox_idx: np.ndarray,
    prox_mask: np.ndarray,
    curve_nearest: np.ndarray | None = None,
    curve_tangent: np.ndarray | None = None,
) -> np.ndarray:
    """Fill the ``(E, N, D)`` float32 observation of every agent (zeros for dead agents)."""
    e, n, dim = positions.shape
    obs = np.zeros((e, n, layout_size(layout)), dtype=np.float32)
    obs[..., layout["C"]] = c[..., None]
    obs[..., layout["grad_C"]] = grad_c
    obs[..., layout["C0"]] = c0[..., None]
    obs[..., layout["grad_C0"]] = grad_c0
    if "link_rel" in layout:
        rel = (gather(positions, link_idx) - positions[:, :, None, :]) * link_mask[..., None]
        obs[..., layout["link_rel"]] = rel.reshape(e, n, -1)
        obs[..., layout["link_C"]] = gather(c, link_idx) * link_mask
        obs[..., layout["link_mask"]] = link_mask
    if "curve_offset" in layout:
        obs[..., layout["curve_offset"]] = curve_nearest - positions
        obs[..., layout["curve_tangent"]] = curve_tangent
    if "proximity_rel" in layout:
        rel = (gather(positions, prox_idx) - positions[:, :, None, :]) * prox_mask[..., None]
        obs[..., layout["proximity_rel"]] = rel.reshape(e, n, -1)
        obs[..., layout["proximity_mask"]] = prox_mask
    obs *= alive[..., None]
    return obs
