"""Who talks to whom: the ring and grid links of the snake laws, and proximity neighbours.

| topology | links per agent (in this order) | used by |
| --- | --- | --- |
| ``"none"`` | none | eq. (1) agents acting alone |
| ``"ring"`` | ``i-2, i-1, i+1, i+2`` (two-hop, one-hop, one-hop, two-hop) | eq. (eqdisc2), the 3D curve |
| ``"grid"`` | ``s-2, s-1, s+1, s+2`` along ``s``; ``r-2, r-1, r+1, r+2`` along ``r``; then the diagonals ``(s+1, r+1), (s+1, r-1), (s-1, r+1), (s-1, r-1)`` for the mixed ``v_ssrr`` term | eq. (ELtemp) on the periodic grid |

Links skip dead agents: on a ring the one-hop neighbours of ``i`` are the nearest *living* agents
along the ring, and the two-hop ones the next living agents after those; on the grid the same holds
along each grid line. A diagonal whose agent is dead is masked out.

Proximity neighbours are the ``k`` nearest living agents within a sensing radius, zero-padded
with a mask; the search (compiled, :func:`swarm_env.kernels.nearest_k`) is all-pairs for small
swarms and a cell list above :data:`swarm_env.kernels.CELL_LIST_THRESHOLD` agents, so its cost
per agent stays flat in N.
"""

from __future__ import annotations

import numpy as np

from swarm_env.kernels import nearest_k


def _next_living(alive: np.ndarray, start: np.ndarray, direction: int) -> np.ndarray:
    """Index of the first living agent at or after ``start`` along a periodic line.

    ``alive`` is ``(B, L)``, ``start`` is ``(B, L)`` of indices into it; ``direction`` is +1 or
    -1. Where nothing lives the result is ``start`` itself.
    """
    b, n = alive.shape
    idx = np.arange(n)
    if direction < 0:
        alive = alive[:, ::-1]
        start = n - 1 - start
    # next_alive[j] = smallest j' >= j (cyclically) with alive[j'], via a reversed running min
    doubled = np.concatenate([alive, alive], axis=1)
    cand = np.where(doubled, np.arange(2 * n), 2 * n)
    nxt = np.minimum.accumulate(cand[:, ::-1], axis=1)[:, ::-1][:, :n]
    out = np.where(nxt < 2 * n, nxt % n, np.broadcast_to(idx, (b, n)))
    result = np.take_along_axis(out, start, axis=1)
    if direction < 0:
        result = n - 1 - result
    return result


def ring_links(alive: np.ndarray) -> np.ndarray:
    """Ring links ``(E, N, 4)``: the living ``i-2, i-1, i+1, i+2``."""
    e, n = alive.shape
    idx = np.broadcast_to(np.arange(n), (e, n))
    after = _next_living(alive, (idx + 1) % n, +1)
    after2 = _next_living(alive, (after + 1) % n, +1)
    before = _next_living(alive, (idx - 1) % n, -1)
    before2 = _next_living(alive, (before - 1) % n, -1)
    return np.stack([before2, before, after, after2], axis=-1)


def grid_links(alive: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Grid links ``(E, N, 12)`` on a periodic ``ns x nr`` grid, agent ``i = s * nr + r``."""
    e, n = alive.shape
    ns, nr = shape
    if ns * nr != n:
        raise ValueError(f"grid shape {shape} holds {ns * nr} agents, but there are {n}")
    grid_alive = alive.reshape(e, ns, nr)
    s_idx, r_idx = np.meshgrid(np.arange(ns), np.arange(nr), indexing="ij")

    def along_s(start_s: np.ndarray, direction: int) -> np.ndarray:
        # lines of constant r, batched (e * nr, ns); start_s is (e, ns, nr)
        line_alive = grid_alive.transpose(0, 2, 1).reshape(e * nr, ns)
        start = start_s.transpose(0, 2, 1).reshape(e * nr, ns)
        return _next_living(line_alive, start, direction).reshape(e, nr, ns).transpose(0, 2, 1)

    def along_r(start_r: np.ndarray, direction: int) -> np.ndarray:
        line_alive = grid_alive.reshape(e * ns, nr)
        return _next_living(line_alive, start_r.reshape(e * ns, nr), direction).reshape(e, ns, nr)

    s_b = np.broadcast_to(s_idx, (e, ns, nr))
    r_b = np.broadcast_to(r_idx, (e, ns, nr))
    s_plus = along_s((s_b + 1) % ns, +1)
    s_plus2 = along_s((s_plus + 1) % ns, +1)
    s_minus = along_s((s_b - 1) % ns, -1)
    s_minus2 = along_s((s_minus - 1) % ns, -1)
    r_plus = along_r((r_b + 1) % nr, +1)
    r_plus2 = along_r((r_plus + 1) % nr, +1)
    r_minus = along_r((r_b - 1) % nr, -1)
    r_minus2 = along_r((r_minus - 1) % nr, -1)
    flat = [
        s_minus2 * nr + r_b,
        s_minus * nr + r_b,
        s_plus * nr + r_b,
        s_plus2 * nr + r_b,
        s_b * nr + r_minus2,
        s_b * nr + r_minus,
        s_b * nr + r_plus,
        s_b * nr + r_plus2,
    ]
    for ds, dr in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        flat.append(np.broadcast_to(((s_idx + ds) % ns) * nr + (r_idx + dr) % nr, (e, ns, nr)))
    return np.stack([f.reshape(e, n) for f in flat], axis=-1)


def link_mask(idx: np.ndarray, alive: np.ndarray) -> np.ndarray:
    """Validity of the links ``idx`` ``(E, N, L)``: a link is invalid when it points at the agent
    itself (too few living agents) or at a dead agent (a grid diagonal), or the agent is dead."""
    n = alive.shape[1]
    self_idx = np.arange(n)[None, :, None]
    target_alive = np.take_along_axis(np.broadcast_to(alive[:, :, None], idx.shape), idx, axis=1)
    return (idx != self_idx) & target_alive & alive[:, :, None]


def proximity(
    positions: np.ndarray, alive: np.ndarray, k: int, radius: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The ``k`` nearest living agents within ``radius`` of each agent, nearest first; ties, and
    distances that differ only by rounding (within ``2^(B - 52)`` relative, ``B`` the bits of an
    index of ``N``: ``2^-38`` at ``N = 10^4``), go to the lower index.

    Returns indices ``(E, N, k)``, distances ``(E, N, k)`` (``inf`` where padded) and the mask.
    """
    e, n, _ = positions.shape
    if k == 0 or n == 0:
        return np.zeros((e, n, k), dtype=np.int64), np.full((e, n, k), np.inf), np.zeros((e, n, k), dtype=bool)
    return nearest_k(positions, alive, k, radius)  # padded with index 0, inf and False
