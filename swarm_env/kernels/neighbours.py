"""Neighbours: the k nearest living agents within the sensing radius, and their mask.

| stage (per env) | batch kernel | computes |
| --- | --- | --- |
| :func:`_neighbours_env` | :func:`nearest_k` | :func:`_nearest_k_env` (indices and distances, nearest first) and the mask ``distance <= radius`` |

The ring and grid links of the snake laws are index arithmetic in :mod:`swarm_env.topology`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel
from swarm_env.kernels.fastmath import _float_to_bits

#: Above this many agents per env the k-nearest search bins agents into cells (a cell list);
#: at or below it, all pairs. Both give the same neighbours (ties go to the lower index).
CELL_LIST_THRESHOLD = 256


@kernel(inline="always")
def _cell_bucket(cx, cy, cz, mask):  # pragma: no cover - compiled
    """The hash-table bucket of the cell ``(cx, cy, cz)`` (``mask`` = table size - 1)."""
    return ((cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791)) & mask


_NO_KEY = np.iinfo(np.int64).max  # an empty slot of a neighbour list


@kernel(inline="always")
def _keep(best, a, key, k):  # pragma: no cover - compiled
    """Offer ``key`` to the sorted list ``best[a, :k]`` of the ``k`` smallest keys so far, without a
    branch: min/max down the list. (A test against the last entry first, skipping the rest, was
    5-15% slower at 10-20 candidates per agent, where it mispredicts; faster only at about 80.)"""
    for s in range(k):
        lo = min(best[a, s], key)
        key = max(best[a, s], key)
        best[a, s] = lo


@kernel(inline="always")
def _gather(sorted_pos, order, positions, e, i, r2, p0, p1, cand_d, cand_j, n_cand):  # pragma: no cover
    """Append the agents ``order[p0:p1]`` within ``sqrt(r2)`` of agent ``i`` (not ``i`` itself) to
    the candidates, without a branch; returns the new count."""
    for p in range(p0, p1):
        j = order[p]
        d2 = 0.0
        for d in range(sorted_pos.shape[1]):
            diff = sorted_pos[p, d] - positions[e, i, d]
            d2 += diff * diff
        cand_d[n_cand] = d2  # appended in any case, kept if close
        cand_j[n_cand] = j
        n_cand += 1 if (j != i) & (d2 <= r2) else 0
    return n_cand


@kernel
def _nearest_k_env(positions, alive, e, radius, idx_out, dist_out):  # pragma: no cover - compiled
    """The ``k`` nearest living neighbours within ``radius`` of every agent of env ``e``, nearest
    first; padded slots get ``inf`` distance and index 0.

    Up to :data:`CELL_LIST_THRESHOLD` agents, all pairs, each pair once: for agent ``i`` the squared
    distances to the agents after it, compacted as they are computed (one loop; a separate
    vectorised distance loop was slower at these lengths), and each pair within radius goes into
    both agents' lists. Above it, a cell list: agents are binned into cubes
    of side ``radius`` and each agent looks only in the 3^dim cubes around its own, which hold
    every agent within ``radius``. The cubes are a dense grid over the agents' bounding box when it
    has at most ``4 N + 64`` of them (then the three cubes of a row are one run of the sorted
    agents), else a hash table of ``2 N`` or more buckets (so the domain may be unbounded). Cost
    O(N) at a fixed density, O(N^2) only if everyone crowds into a few cubes.

    Candidates within radius are compacted without branches and offered to the agent's list as one
    int64 key each: the bits of the squared distance (which sort as the distance does) with the
    low ``B`` bits replaced by the neighbour's index, ``B`` the bits an index of ``N`` needs. Ties,
    and distances equal to within ``2^(B - 52)`` relative (``2^-38`` at ``N = 10^4``), go to the lower
    index, whatever order the candidates came in, so both searches give the same lists. The
    distances reported are computed afresh from the positions.
    """
    n = positions.shape[1]
    dim = positions.shape[2]
    k = idx_out.shape[2]
    r2 = radius * radius
    shift = 1
    while (1 << shift) < n:
        shift += 1
    low = (np.int64(1) << shift) - 1
    cand_d = np.empty(n)  # one agent's candidates within radius (each agent at most once)
    cand_j = np.empty(n, np.int64)
    best = np.full((n, k), _NO_KEY, np.int64)
    cells = n > CELL_LIST_THRESHOLD
    if cells:
        inv = 1.0 / radius
        cell = np.zeros((n, 3), np.int64)
        lo = np.full(3, np.iinfo(np.int64).max, np.int64)
        hi = np.full(3, np.iinfo(np.int64).min, np.int64)
        for i in range(n):
            if alive[e, i]:
                for d in range(dim):
                    cell[i, d] = np.int64(math.floor(positions[e, i, d] * inv))
                for d in range(3):
                    lo[d] = min(lo[d], cell[i, d])
                    hi[d] = max(hi[d], cell[i, d])
        # a dense grid over the agents' bounding box if it has at most 4 N + 64 cubes (rows of
        # cubes are then contiguous), else a hash table of 2 N or more buckets
        span = 1
        for d in range(3):
            if hi[d] >= lo[d] and span <= 4 * n + 64:
                span *= min(hi[d] - lo[d] + 1, 4 * n + 65)
        dense = span <= 4 * n + 64
        gx, gy = hi[0] - lo[0] + 1, hi[1] - lo[1] + 1
        if dense:
            size = span
        else:
            size = 1
            while size < 2 * n:
                size *= 2
        mask = size - 1
        start = np.zeros(size + 1, np.int64)
        order = np.empty(n, np.int64)
        bucket = np.empty(n, np.int64)
        for i in range(n):
            if alive[e, i]:
                if dense:
                    h = ((cell[i, 2] - lo[2]) * gy + cell[i, 1] - lo[1]) * gx + cell[i, 0] - lo[0]
                else:
                    h = _cell_bucket(cell[i, 0], cell[i, 1], cell[i, 2], mask)
                bucket[i] = h
                start[h + 1] += 1
        for h in range(size):
            start[h + 1] += start[h]
        fill = start[:size].copy()
        for i in range(n):
            if alive[e, i]:
                order[fill[bucket[i]]] = i
                fill[bucket[i]] += 1
        n_live = start[size]
        sorted_pos = np.empty((n_live, dim))  # positions in bucket order: scans read them in a row
        for p in range(n_live):
            for d in range(dim):
                sorted_pos[p, d] = positions[e, order[p], d]
        seen = np.full(0 if dense else size, -1, np.int64)  # seen[h] == i: bucket h scanned for agent i
    else:
        n_live = n
        order = np.arange(n)
    for v in range(n_live):  # agents in bucket order: the neighbours' buckets stay in cache
        i = order[v]
        if not alive[e, i]:
            continue
        n_cand = 0
        if cells:
            reach2 = 1 if dim == 3 else 0
            if dense:  # the cubes x - 1 .. x + 1 of a row are one range of the sorted agents
                x_lo, x_hi = max(cell[i, 0] - 1, lo[0]) - lo[0], min(cell[i, 0] + 1, hi[0]) - lo[0]
                for b in range(-1, 2):
                    y = cell[i, 1] + b
                    for c in range(-reach2, reach2 + 1):
                        z = cell[i, 2] + c
                        if y < lo[1] or y > hi[1] or z < lo[2] or z > hi[2]:
                            continue
                        row = ((z - lo[2]) * gy + y - lo[1]) * gx
                        n_cand = _gather(sorted_pos, order, positions, e, i, r2, start[row + x_lo],
                                         start[row + x_hi + 1], cand_d, cand_j, n_cand)
            else:
                for a in range(-1, 2):
                    for b in range(-1, 2):
                        for c in range(-reach2, reach2 + 1):
                            h = _cell_bucket(cell[i, 0] + a, cell[i, 1] + b, cell[i, 2] + c, mask)
                            if seen[h] == i:  # two cubes may share a bucket: scan it once
                                continue
                            seen[h] = i
                            n_cand = _gather(sorted_pos, order, positions, e, i, r2, start[h], start[h + 1],
                                             cand_d, cand_j, n_cand)
            for q in range(n_cand):  # each agent gathers all its own candidates
                _keep(best, i, (_float_to_bits(cand_d[q]) & ~low) | cand_j[q], k)
        else:
            x0 = positions[e, i, 0]
            x1 = positions[e, i, 1]
            if dim == 2:
                for j in range(i + 1, n):
                    a0 = positions[e, j, 0] - x0
                    a1 = positions[e, j, 1] - x1
                    d2 = a0 * a0 + a1 * a1
                    cand_d[n_cand] = d2  # appended in any case, kept (no branch) if close and alive
                    cand_j[n_cand] = j
                    n_cand += 1 if (d2 <= r2) & alive[e, j] else 0
            else:
                x2 = positions[e, i, 2]
                for j in range(i + 1, n):
                    a0 = positions[e, j, 0] - x0
                    a1 = positions[e, j, 1] - x1
                    a2 = positions[e, j, 2] - x2
                    d2 = a0 * a0 + a1 * a1 + a2 * a2
                    cand_d[n_cand] = d2
                    cand_j[n_cand] = j
                    n_cand += 1 if (d2 <= r2) & alive[e, j] else 0
            for q in range(n_cand):  # each pair is met once and enters both lists
                key = _float_to_bits(cand_d[q]) & ~low
                _keep(best, i, key | cand_j[q], k)
                _keep(best, cand_j[q], key | i, k)
    for i in range(n):
        for s in range(k):
            key = best[i, s]
            if key == _NO_KEY:
                idx_out[e, i, s] = 0
                dist_out[e, i, s] = np.inf
            else:
                j = key & low
                d2 = 0.0
                for d in range(dim):
                    diff = positions[e, j, d] - positions[e, i, d]
                    d2 += diff * diff
                idx_out[e, i, s] = j
                dist_out[e, i, s] = math.sqrt(d2)


@kernel
def _neighbours_env(positions, alive, e, radius, idx_out, dist_out, mask_out):  # pragma: no cover - compiled
    """:func:`_nearest_k_env` for env ``e``, and ``mask_out = dist_out <= radius`` (False in the
    padded slots)."""
    _nearest_k_env(positions, alive, e, radius, idx_out, dist_out)
    for i in range(dist_out.shape[1]):
        for s in range(dist_out.shape[2]):
            mask_out[e, i, s] = dist_out[e, i, s] <= radius


def _neighbours(positions, alive, radius, idx_out, dist_out, mask_out):  # pragma: no cover - compiled
    """:func:`_neighbours_env` for every env."""
    for e in prange(positions.shape[0]):
        _neighbours_env(positions, alive, e, radius, idx_out, dist_out, mask_out)


_neighbours_serial, _neighbours_parallel = serial_and_parallel(_neighbours)


def nearest_k(positions: np.ndarray, alive: np.ndarray, k: int, radius: float) -> tuple[np.ndarray, ...]:
    """Indices, distances and mask ``(E, N, k)`` of the ``k`` nearest living agents within
    ``radius``, by :func:`_neighbours_env` (padded slots: index 0, distance ``inf``, mask False)."""
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    e, n, _ = positions.shape
    idx = np.empty((e, n, k), dtype=np.int64)
    dist = np.empty((e, n, k))
    mask = np.empty((e, n, k), dtype=np.bool_)
    pick(_neighbours_serial, _neighbours_parallel, e, n)(
        positions, np.ascontiguousarray(alive), float(radius), idx, dist, mask)
    return idx, dist, mask
