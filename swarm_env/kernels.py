"""Compiled inner loops (numba): the whole step of the common scenarios, and each of its stages.

| function | computes | paper |
| --- | --- | --- |
| :func:`_field_points` | ``C`` and ``grad C`` at a batch of points | eqs. (confunction), (concfunction) |
| :func:`_sense_env` | the field at the agents and the circle/sphere target (``C0``, ``grad C0``, nearest point, distance, tangent) | Sections II and V |
| :func:`_euler_env` | the speed clip and the forward-Euler step | first-order kinematics of every law |
| :func:`_nearest_k_env` | the k nearest agents within the sensing radius (all pairs, or a cell list) | |
| :func:`_reward_env` | the reward terms of :mod:`swarm_env.rewards` | |
| :func:`_fill_env` | the observation of :mod:`swarm_env.observations` | |
| :func:`_messages_env` | the lossy-link buffer of :class:`swarm_env.faults.MessageBuffer` | |
| :func:`_received_env` | that buffer written into the link blocks of the observation | |
| :func:`_circle_world_step` | all of the above for one env after another: the fused step | |

Each per-env function above is the only implementation of what it computes. The batch kernels
(``_bump_field``, ``_circle_target``, ``_nearest_k``, ``_euler_step``, ``_reward_terms``,
``_fill_observation``, ``_messages``, ``_received``) loop one of them over the envs for the stage-by-stage path (the curve and
level-set targets, and resets); :func:`_circle_world_step` calls them all per env.
Each kernel is compiled twice from the same source, serial (small batches) and parallel over envs
(``prange``), and cached on disk (``cache=True``), so only the first run on a machine pays the
compile time (about 11 s for the serial builds, 20 s more for the parallel ones).
"""
from __future__ import annotations

import math
import types

import numpy as np
from llvmlite import ir as llvm_ir
from numba import njit, prange
from numba import types as nb_types
from numba.extending import intrinsic

# Threading layer: numba's default (TBB if installed, else OpenMP, else workqueue). The step is one
# parallel region (the fused kernel), and on the 2-core machine of the README OpenMP ran it at
# 2.2 ms at E = 1024 with a spread of a few percent, workqueue at 2.4-3.9 ms; under PPO with
# torch in the same process OpenMP was also ahead (220k against 191k agent-steps/s at E = 256).
# The earlier choice of workqueue dated from a step of six parallel regions, where OpenMP's
# spinning threads hurt on a loaded machine; the staged path (curve and level-set targets) still
# has several regions and is about 2x slower under OpenMP when other processes compete. Set
# NUMBA_THREADING_LAYER=workqueue for a machine that is always shared.


def _renamed(fn, suffix: str):
    """A copy of ``fn`` under another name. numba's on-disk cache is keyed by the function's
    name, not by the compile flags, so the serial and parallel builds of one source need two
    names or the second would load the first from the cache."""
    copy = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = fn.__qualname__ + suffix
    copy.__doc__ = fn.__doc__
    return copy


#: Below this many (env, point) pairs, or with one env, the serial build runs. The fused step
#: gained from two threads from E = 4 envs of 25 agents up (32 against 37 us; 158 against 311 us
#: at E = 64), so the bar is low.
PARALLEL_THRESHOLD = 128


#: Every kernel is compiled with these flags: ``contract`` lets the compiler fuse ``a * b + c``
#: into one FMA instruction (more accurate, not less); nothing is reordered, so results do not
#: depend on vector width or on which kernel ran.
FLAGS = {"cache": True, "nogil": True, "fastmath": {"contract"}}


@intrinsic
def _bits_to_float(typingctx, bits):  # pragma: no cover - compiled
    """Reinterpret the 64 bits of an int64 as a float64 (an LLVM bitcast)."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.DoubleType())

    return nb_types.float64(nb_types.int64), codegen


@intrinsic
def _float_to_bits(typingctx, x):  # pragma: no cover - compiled
    """The 64 bits of a float64 as an int64 (an LLVM bitcast): for ``x >= 0`` they sort as ``x`` does."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], llvm_ir.IntType(64))

    return nb_types.int64(nb_types.float64), codegen


_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # ln 2 split in two (Cody and Waite) for an exact reduction
_LN2_LO = 1.90821492927058770002e-10


@njit(**FLAGS, inline="always")
def _exp(x):  # pragma: no cover - compiled
    """``exp(x)`` to within 1 ulp of ``math.exp`` on ``[-708, 709]`` (checked in the tests), in
    plain arithmetic so that loops over points vectorise (``math.exp`` is a library call the
    compiler cannot vectorise without Intel's SVML). ``x = n ln 2 + r`` with ``|r| <= ln 2 / 2``,
    ``exp(r)`` by its Taylor series to ``r^13`` (truncation below 1e-17), times ``2^n`` built from
    its bits. Arguments are clamped to ``[-708, 709]``: below, the result is < 1e-307 instead of
    a subnormal."""
    x = min(max(x, -708.0), 709.0)
    n = math.floor(x * _LOG2E + 0.5)
    r = (x - n * _LN2_HI) - n * _LN2_LO
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    return p * _bits_to_float((np.int64(n) + 1023) << 52)


@njit(**FLAGS, inline="always")
def _tanh(y):  # pragma: no cover - compiled
    """``tanh(y) = sign(y) (1 - 2 / (exp(2 |y|) + 1))`` with :func:`_exp`: within a few 1e-16
    of ``math.tanh`` in absolute terms (checked in the tests), which is the accuracy ``C`` is
    used at; exactly +-1 beyond ``|y| = 20``."""
    t = 1.0 - 2.0 / (_exp(2.0 * min(abs(y), 20.0)) + 1.0)
    return t if y >= 0.0 else -t


@njit(**FLAGS, inline="always")
def _field_points(px, py, pz, npts, dim, centres, sigma, weights, offset, e, c, g0, g1, g2):  # pragma: no cover
    """Eqs. (confunction)/(concfunction) at the ``npts`` points ``(px, py[, pz])`` of env ``e``:
    ``C = tanh(F - offset)``, ``F = sum_m w_m exp(-|x - x_m|^2 / s_m^2)``, and
    ``grad C = (1 - C^2) sum_m w_m exp(...) (-2 (x - x_m) / s_m^2)``, into ``c`` and ``g0, g1, g2``
    (``g2`` untouched in 2D).

    Points are stored by coordinate (1D arrays) and the loop over bumps is outside the loop over
    points, so the inner loop runs on vectors of points; bumps are summed in order ``m = 0, 1,
    ...`` as in the formula.
    """
    for q in range(npts):
        c[q] = 0.0
        g0[q] = 0.0
        g1[q] = 0.0
    if dim == 3:
        for q in range(npts):
            g2[q] = 0.0
    for m in range(centres.shape[1]):
        inv = 1.0 / (sigma[e, m] * sigma[e, m])
        w = weights[e, m]
        cx = centres[e, m, 0]
        cy = centres[e, m, 1]
        if dim == 2:
            for q in range(npts):
                d0 = px[q] - cx
                d1 = py[q] - cy
                b = w * _exp(-(d0 * d0 + d1 * d1) * inv)
                c[q] += b
                cb = -2.0 * inv * b
                g0[q] += cb * d0
                g1[q] += cb * d1
        else:
            cz = centres[e, m, 2]
            for q in range(npts):
                d0 = px[q] - cx
                d1 = py[q] - cy
                d2 = pz[q] - cz
                b = w * _exp(-(d0 * d0 + d1 * d1 + d2 * d2) * inv)
                c[q] += b
                cb = -2.0 * inv * b
                g0[q] += cb * d0
                g1[q] += cb * d1
                g2[q] += cb * d2
    for q in range(npts):
        cq = _tanh(c[q] - offset)
        s = 1.0 - cq * cq
        c[q] = cq
        g0[q] *= s
        g1[q] *= s
    if dim == 3:
        for q in range(npts):
            g2[q] *= (1.0 - c[q] * c[q])


@njit(**FLAGS)
def _sense_env(points, e, field_at_points, circle, centre, radius, centres, sigma, weights, offset,
               c_out, grad_out, level, level_grad, nearest, distance, tangent):  # pragma: no cover
    """What the agents of env ``e`` sense: the field at ``points`` (if ``field_at_points``) and,
    if ``circle``, the prescribed circle/sphere target of :class:`swarm_env.targets.CircleTarget`:
    ``p = c + R u`` with ``u = (x - c) / r``, ``C0 = C(p)``,
    ``grad C0 = (R / r) (I - u u^T) grad C(p)``, distance ``|r - R|``, in 2D the tangent
    ``perp(-u) = (u_y, -u_x)`` and in 3D none (zero). One :func:`_field_points` call covers the
    points and their targets. ``centre`` is ``(E, dim)``, ``radius`` ``(E,)``; the outputs not asked
    for are not written.
    """
    n, dim = points.shape[1], points.shape[2]
    first = 0 if field_at_points else n  # scratch columns: [points | targets]
    last = 2 * n if circle else n
    buf = np.zeros((11, 2 * n))  # one allocation for all the scratch rows
    px, py, pz, f, g0, g1, g2 = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6]
    ux, uy, uz, ratio = buf[7], buf[8], buf[9], buf[10]
    for q in range(n):
        px[q] = points[e, q, 0]
        py[q] = points[e, q, 1]
        if dim == 3:
            pz[q] = points[e, q, 2]
    if circle:
        rad = radius[e]
        for q in range(n):
            a0 = px[q] - centre[e, 0]
            a1 = py[q] - centre[e, 1]
            a2 = pz[q] - centre[e, 2] if dim == 3 else 0.0
            r = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
            if r > 1e-12:
                ux[q], uy[q], uz[q], ratio[q] = a0 / r, a1 / r, a2 / r, rad / r
            else:  # the projection of the centre is undefined: pick the first axis, zero gradient
                ux[q], uy[q], uz[q], ratio[q] = 1.0, 0.0, 0.0, 0.0
            distance[e, q] = abs(r - rad)
            px[n + q] = centre[e, 0] + rad * ux[q]
            py[n + q] = centre[e, 1] + rad * uy[q]
            pz[n + q] = centre[e, 2] + rad * uz[q] if dim == 3 else 0.0
    _field_points(px[first:last], py[first:last], pz[first:last], last - first, dim, centres, sigma, weights,
                  offset, e, f[first:last], g0[first:last], g1[first:last], g2[first:last])
    if field_at_points:
        for q in range(n):
            c_out[e, q] = f[q]
            grad_out[e, q, 0] = g0[q]
            grad_out[e, q, 1] = g1[q]
            if dim == 3:
                grad_out[e, q, 2] = g2[q]
    if circle:
        for q in range(n):
            t = n + q
            gu = g0[t] * ux[q] + g1[t] * uy[q] + (g2[t] * uz[q] if dim == 3 else 0.0)
            level[e, q] = f[t]
            level_grad[e, q, 0] = ratio[q] * (g0[t] - gu * ux[q])
            level_grad[e, q, 1] = ratio[q] * (g1[t] - gu * uy[q])
            nearest[e, q, 0] = px[t]
            nearest[e, q, 1] = py[t]
            if dim == 2:
                tangent[e, q, 0] = uy[q]
                tangent[e, q, 1] = -ux[q]
            else:
                level_grad[e, q, 2] = ratio[q] * (g2[t] - gu * uz[q])
                nearest[e, q, 2] = pz[t]
                tangent[e, q, 0] = 0.0
                tangent[e, q, 1] = 0.0
                tangent[e, q, 2] = 0.0


@njit(**FLAGS)
def all_finite(values) -> bool:  # pragma: no cover - compiled
    """True if no entry of the float array ``values`` is NaN or infinite (one pass, no temporary:
    ``np.isfinite(a).all()`` costs a microsecond of numpy overhead on a small array). ``x - x`` is
    0 for a finite ``x`` and NaN otherwise; without an early exit the loop vectorises (4 us
    instead of 23 for the actions of E = 1024 envs of 25 agents)."""
    flat = values.ravel()
    ok = True
    for q in range(flat.size):
        x = flat[q]
        ok &= (x - x) == 0.0
    return ok


@njit(**FLAGS)
def _clip_scale(actions, scale, out):  # pragma: no cover - compiled
    """``out = clip(actions, -1, 1) * scale`` in one pass; NaN and infinities pass unclipped (an
    infinite command is an error to report, not a full-speed one to execute)."""
    flat = out.reshape(-1)
    for q, x in enumerate(actions.flat):
        flat[q] = (min(max(x, -1.0), 1.0) if math.isfinite(x) else x) * scale


def clip_scale(actions, scale: float) -> np.ndarray:
    """``clip(actions, -1, 1) * scale`` as a new float64 array of the same shape, by
    :func:`_clip_scale` (non-finite entries are passed on, not clipped)."""
    actions = np.asarray(actions)
    if actions.dtype not in (np.float32, np.float64):
        actions = actions.astype(np.float64)  # one compiled version per dtype: keep to two
    out = np.empty(actions.shape)
    _clip_scale(actions, float(scale), out)
    return out


@njit(**FLAGS)
def _euler_env(positions, velocity, alive, e, v_max, dt, r2max, displacement, clipped, outside):  # pragma: no cover
    """First-order kinematics of env ``e``: for each living agent clip ``|v|`` to ``v_max`` and
    take ``x <- x + dt v`` (forward Euler); flag those now farther than ``sqrt(r2max)`` from the
    origin. Dead agents get zero displacement."""
    dim = positions.shape[2]
    for i in range(positions.shape[1]):
        clipped[e, i] = False
        outside[e, i] = False
        if not alive[e, i]:
            for d in range(dim):
                displacement[e, i, d] = 0.0
            continue
        sp2 = 0.0
        for d in range(dim):
            sp2 += velocity[e, i, d] * velocity[e, i, d]
        scale = 1.0
        if sp2 > v_max * v_max:
            if math.isinf(sp2):  # |v| overflows: take the norm of v / max|v_d| instead
                big = 0.0
                for d in range(dim):
                    big = max(big, abs(velocity[e, i, d]))
                sp2 = 0.0
                for d in range(dim):
                    sp2 += (velocity[e, i, d] / big) ** 2
                scale = v_max / (big * math.sqrt(sp2))
            else:
                scale = v_max / math.sqrt(sp2)
            clipped[e, i] = True
        r2 = 0.0
        for d in range(dim):
            step = dt * scale * velocity[e, i, d]
            displacement[e, i, d] = step
            positions[e, i, d] += step
            r2 += positions[e, i, d] * positions[e, i, d]
        outside[e, i] = r2 > r2max


#: Above this many agents per env the k-nearest search bins agents into cells (a cell list);
#: at or below it, all pairs. Both give the same neighbours (ties go to the lower index).
CELL_LIST_THRESHOLD = 256


@njit(**FLAGS, inline="always")
def _cell_bucket(cx, cy, cz, mask):  # pragma: no cover - compiled
    """The hash-table bucket of the cell ``(cx, cy, cz)`` (``mask`` = table size - 1)."""
    return ((cx * 73856093) ^ (cy * 19349663) ^ (cz * 83492791)) & mask


_NO_KEY = np.iinfo(np.int64).max  # an empty slot of a neighbour list


@njit(**FLAGS, inline="always")
def _keep(best, a, key, k):  # pragma: no cover - compiled
    """Offer ``key`` to the sorted list ``best[a, :k]`` of the ``k`` smallest keys so far, without a
    branch: min/max down the list. (A test against the last entry first, skipping the rest, was
    5-15% slower at 10-20 candidates per agent, where it mispredicts; faster only at about 80.)"""
    for s in range(k):
        lo = min(best[a, s], key)
        key = max(best[a, s], key)
        best[a, s] = lo


@njit(**FLAGS, inline="always")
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


@njit(**FLAGS)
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


@njit(**FLAGS)
def _reward_env(displacement, tangent, relative_error, nearest_distance, alive, e, dt, progress_speed,
                progress_band, min_distance, w_error, w_progress, w_collision,
                error, progress, collision, total):  # pragma: no cover
    """The reward terms of :mod:`swarm_env.rewards` for every agent of env ``e`` (zero where
    ``alive`` is False)."""
    for i in range(displacement.shape[1]):
        if not alive[e, i]:
            error[e, i] = 0.0
            progress[e, i] = 0.0
            collision[e, i] = 0.0
            total[e, i] = 0.0
            continue
        speed = 0.0
        for d in range(displacement.shape[2]):
            speed += displacement[e, i, d] * tangent[e, i, d]
        speed /= dt * progress_speed
        speed = min(1.0, max(-1.0, speed))
        gate = max(0.0, 1.0 - relative_error[e, i] / progress_band)
        error[e, i] = -relative_error[e, i]
        progress[e, i] = speed * gate
        collision[e, i] = -1.0 if nearest_distance[e, i, 0] < min_distance else 0.0
        total[e, i] = w_error * error[e, i] + w_progress * progress[e, i] + w_collision * collision[e, i]


@njit(**FLAGS)
def _fill_env(out, e, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
              prox_idx, prox_mask, k, curve_nearest, curve_tangent, offsets):  # pragma: no cover
    """Write the observation of every agent of env ``e`` (layout of :mod:`swarm_env.observations`);
    ``offsets`` holds the start of each block, -1 where a block is absent; the first ``k``
    proximity slots are observed."""
    n, dim = positions.shape[1], positions.shape[2]
    n_links = link_idx.shape[2]
    o_c, o_gc, o_c0, o_gc0, o_lrel, o_lc, o_lmask, o_coff, o_ctan, o_prel, o_pmask = (
        offsets[0], offsets[1], offsets[2], offsets[3], offsets[4], offsets[5],
        offsets[6], offsets[7], offsets[8], offsets[9], offsets[10],
    )
    for i in range(n):
        if not alive[e, i]:
            for q in range(out.shape[2]):
                out[e, i, q] = 0.0
            continue
        # the agent's own position in locals: the compiler cannot tell that the stores to ``out``
        # leave ``positions`` alone, and would reload it after each one
        x0 = positions[e, i, 0]
        x1 = positions[e, i, 1]
        x2 = positions[e, i, 2] if dim == 3 else 0.0
        out[e, i, o_c] = c[e, i]
        out[e, i, o_c0] = level[e, i]
        for d in range(dim):
            out[e, i, o_gc + d] = grad_c[e, i, d]
            if o_gc0 >= 0:  # observe="paper" withholds grad_C0
                out[e, i, o_gc0 + d] = level_grad[e, i, d]
        if o_lrel >= 0:
            for slot in range(n_links):
                j = link_idx[e, i, slot]  # a valid index even where the slot is empty
                live = link_mask[e, i, slot]
                q = o_lrel + slot * dim
                r0 = positions[e, j, 0] - x0  # loaded in any case, so that the choices below are
                r1 = positions[e, j, 1] - x1  # selects, not branches (the masks are irregular)
                cj = c[e, j]
                out[e, i, q] = r0 if live else 0.0
                out[e, i, q + 1] = r1 if live else 0.0
                if dim == 3:
                    r2 = positions[e, j, 2] - x2
                    out[e, i, q + 2] = r2 if live else 0.0
                out[e, i, o_lc + slot] = cj if live else 0.0
                out[e, i, o_lmask + slot] = 1.0 if live else 0.0
        if o_coff >= 0:
            for d in range(dim):
                out[e, i, o_coff + d] = curve_nearest[e, i, d] - positions[e, i, d]
                out[e, i, o_ctan + d] = curve_tangent[e, i, d]
        if o_prel >= 0:
            for slot in range(k):
                j = prox_idx[e, i, slot]
                live = prox_mask[e, i, slot]
                q = o_prel + slot * dim
                r0 = positions[e, j, 0] - x0
                r1 = positions[e, j, 1] - x1
                out[e, i, q] = r0 if live else 0.0
                out[e, i, q + 1] = r1 if live else 0.0
                if dim == 3:
                    r2 = positions[e, j, 2] - x2
                    out[e, i, q + 2] = r2 if live else 0.0
                out[e, i, o_pmask + slot] = 1.0 if live else 0.0


@njit(**FLAGS)
def _messages_env(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, e,
                  rel, c, age, source):  # pragma: no cover - compiled
    """Lossy links of env ``e`` (:class:`swarm_env.faults.MessageBuffer`): link ``l`` of agent
    ``i`` carries the linked agent's position relative to ``i`` and its sensed ``C`` (zero on a
    dead link, whose source is -1); it arrives if ``draws >= loss``, if its source changed
    (re-linking) or if the env is ``fresh``. An arrived message resets its age to 0, others age
    by one step."""
    n, n_links, dim = link_idx.shape[1], link_idx.shape[2], positions.shape[2]
    for i in range(n):
        for slot in range(n_links):
            j = link_idx[e, i, slot]
            m = 1.0 if link_mask[e, i, slot] else 0.0
            src = j if link_mask[e, i, slot] else -1
            if draws[e, i, slot] >= loss or src != source[e, i, slot] or fresh[e]:
                for d in range(dim):
                    rel[e, i, slot, d] = (positions[e, j, d] - positions[e, i, d]) * m
                c[e, i, slot] = sensed_c[e, j] * m
                age[e, i, slot] = 0.0
            else:
                age[e, i, slot] += 1.0
            source[e, i, slot] = src


@njit(**FLAGS)
def _received_env(obs, e, alive, rel, c, age, o_rel, o_c, o_age):  # pragma: no cover - compiled
    """Write the message buffer of env ``e`` into the link blocks of its observations (starting at
    ``o_rel``, ``o_c``, ``o_age``): the last received relative positions, ``C`` and ages; zero for
    dead agents."""
    n_links, dim = rel.shape[2], rel.shape[3]
    for i in range(rel.shape[1]):
        live = alive[e, i]
        for slot in range(n_links):
            for d in range(dim):
                obs[e, i, o_rel + slot * dim + d] = rel[e, i, slot, d] if live else 0.0
            obs[e, i, o_c + slot] = c[e, i, slot] if live else 0.0
            obs[e, i, o_age + slot] = age[e, i, slot] if live else 0.0


# ---------------------------------------------------------------------------- batch kernels
# Each loops one of the functions above over every env (``prange``: parallel in the parallel build).

def _received(obs, alive, rel, c, age, o_rel, o_c, o_age):  # pragma: no cover - compiled
    """:func:`_received_env` for every env."""
    for e in prange(obs.shape[0]):
        _received_env(obs, e, alive, rel, c, age, o_rel, o_c, o_age)


def _bump_field(points, centres, sigma, weights, offset, c_out, grad_out):  # pragma: no cover - compiled
    """The field of :func:`_field_points` at every point of every env."""
    for e in prange(points.shape[0]):
        _sense_env(points, e, True, False, points[:, 0], weights[:, 0], centres, sigma, weights, offset,
                   c_out, grad_out, c_out, grad_out, grad_out, c_out, grad_out)


def _circle_target(points, centre, radius, centres, sigma, weights, offset,
                   level, level_grad, nearest, distance, tangent):  # pragma: no cover - compiled
    """The circle/sphere target of :func:`_sense_env` at every point of every env."""
    for e in prange(points.shape[0]):
        _sense_env(points, e, False, True, centre, radius, centres, sigma, weights, offset,
                   level, level_grad, level, level_grad, nearest, distance, tangent)


def _nearest_k(positions, alive, radius, idx_out, dist_out):  # pragma: no cover - compiled
    """:func:`_nearest_k_env` for every env."""
    for e in prange(positions.shape[0]):
        _nearest_k_env(positions, alive, e, radius, idx_out, dist_out)


def _euler_step(positions, velocity, alive, v_max, dt, domain_radius,
                displacement, clipped, outside):  # pragma: no cover - compiled
    """:func:`_euler_env` for every env."""
    r2max = domain_radius * domain_radius
    for e in prange(positions.shape[0]):
        _euler_env(positions, velocity, alive, e, v_max, dt, r2max, displacement, clipped, outside)


def _fill_observation(out, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                      prox_idx, prox_mask, curve_nearest, curve_tangent, offsets):  # pragma: no cover
    """:func:`_fill_env` for every env."""
    k = prox_idx.shape[2]
    for e in prange(positions.shape[0]):
        _fill_env(out, e, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                  prox_idx, prox_mask, k, curve_nearest, curve_tangent, offsets)


def _reward_terms(displacement, tangent, relative_error, nearest_distance, alive, dt, progress_speed,
                  progress_band, min_distance, w_error, w_progress, w_collision,
                  error, progress, collision, total):  # pragma: no cover - compiled
    """:func:`_reward_env` for every env; ``nearest_distance`` is ``(E, N, >= 1)``, slot 0 read."""
    for e in prange(displacement.shape[0]):
        _reward_env(displacement, tangent, relative_error, nearest_distance, alive, e, dt, progress_speed,
                    progress_band, min_distance, w_error, w_progress, w_collision,
                    error, progress, collision, total)


def _messages(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, rel, c, age, source):  # pragma: no cover
    """:func:`_messages_env` for every env."""
    for e in prange(positions.shape[0]):
        _messages_env(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, e, rel, c, age, source)


def _circle_world_step(positions, velocity, alive, params, centres, sigma, weights, target_centre, target_radius,
                       old_tangent, link_idx, link_mask, obs_k, offsets, noise_c, noise_g, fail_pre,
                       t, steps, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c,
                       sensed_g, obs):  # pragma: no cover - compiled
    """A whole step of a bump field with a circle/sphere target, one env at a time, in one pass:
    :func:`_euler_env`, then :func:`_sense_env` (the field and the target) at every agent,
    :func:`_nearest_k_env`, :func:`_reward_env` and :func:`_fill_env`, the same functions the
    batch kernels above loop over. Agents that leave the domain are marked dead in ``alive``.
    ``params`` holds the scalars in the order of :func:`step_params`. The clock advances here too:
    ``t += dt`` and ``steps += 1`` per env, ``truncated = steps >= max_cycles``. Returns the number
    of agents removed (left the domain or failed) over all envs.

    The outputs come in blocks (fewer arguments to pass): ``flags`` ``(4, E, N)`` is
    ``was_alive, clipped, outside, failed``; ``scalars`` ``(8, E, N)`` is ``c, level, distance,
    relative_error, error, progress, collision, total``; ``vectors`` ``(5, E, N, dim)`` is
    ``displacement, grad_c, level_grad, nearest, tangent`` (:data:`STEP_BLOCKS`).

    Sensor noise (:func:`swarm_env.faults.sensor_noise`, drawn beforehand): ``sensed_c = c +
    noise_c`` where ``noise_c`` has the shape of ``c``, and the same for the gradient; without
    noise, pass a zero-size ``noise_*`` and ``sensed_*`` the very arrays ``c`` and ``grad_c``
    (the observation reads the sensed values, the rewards the true ones). Failures
    (:func:`swarm_env.faults.failures`, drawn beforehand for every agent): ``fail_pre`` ``(E, N)``
    marks the agents that fail this step if they are alive and still inside the domain; they are
    removed like those that leave it. Without failures ``fail_pre`` has size zero.

    Where an agent left (``outside``), the links must be rebuilt and the observations refilled:
    the ``link_*`` blocks here used the links from before the step.
    """
    was_alive, clipped, outside, failed = flags[0], flags[1], flags[2], flags[3]
    c, level, distance, relative_error = scalars[0], scalars[1], scalars[2], scalars[3]
    error, progress, collision, total = scalars[4], scalars[5], scalars[6], scalars[7]
    displacement, grad_c, level_grad, nearest, tangent = vectors[0], vectors[1], vectors[2], vectors[3], vectors[4]
    (v_max, dt, domain_radius, offset, sensing_radius, progress_speed, progress_band, min_distance,
     w_error, w_progress, w_collision, max_cycles) = (params[0], params[1], params[2], params[3], params[4],
                                                      params[5], params[6], params[7], params[8], params[9],
                                                      params[10], params[11])
    n_env, n, dim = positions.shape
    k = prox_idx.shape[2]
    r2max = domain_radius * domain_radius
    removed = 0
    for e in prange(n_env):
        for i in range(n):
            was_alive[e, i] = alive[e, i]
        _euler_env(positions, velocity, alive, e, v_max, dt, r2max, displacement, clipped, outside)
        for i in range(n):
            failed[e, i] = fail_pre.size > 0 and fail_pre[e, i] and alive[e, i] and not outside[e, i]
            outside[e, i] = outside[e, i] or failed[e, i]
            if outside[e, i]:
                alive[e, i] = False
                removed += 1
        t[e] += dt
        steps[e] += 1
        truncated[e] = steps[e] >= max_cycles
        _sense_env(positions, e, True, True, target_centre, target_radius, centres, sigma, weights, offset,
                   c, grad_c, level, level_grad, nearest, distance, tangent)
        for i in range(n):
            relative_error[e, i] = distance[e, i] / target_radius[e]
        _nearest_k_env(positions, alive, e, sensing_radius, prox_idx, prox_dist)
        for i in range(n):
            for s in range(k):
                prox_mask[e, i, s] = prox_dist[e, i, s] <= sensing_radius
        _reward_env(displacement, old_tangent, relative_error, prox_dist, was_alive, e, dt, progress_speed,
                    progress_band, min_distance, w_error, w_progress, w_collision, error, progress, collision, total)
        if noise_c.size:
            for i in range(n):
                sensed_c[e, i] = c[e, i] + noise_c[e, i]
        if noise_g.size:
            for i in range(n):
                for d in range(dim):
                    sensed_g[e, i, d] = grad_c[e, i, d] + noise_g[e, i, d]
        _fill_env(obs, e, positions, alive, sensed_c, sensed_g, level, level_grad, link_idx, link_mask,
                  prox_idx, prox_mask, obs_k, nearest, tangent, offsets)
    return removed


_reward_terms_serial = njit(**FLAGS)(_reward_terms)
_reward_terms_parallel = njit(**FLAGS, parallel=True)(_renamed(_reward_terms, "_parallel"))
_euler_step_serial = njit(**FLAGS)(_euler_step)
_euler_step_parallel = njit(**FLAGS, parallel=True)(_renamed(_euler_step, "_parallel"))
_fill_observation_serial = njit(**FLAGS)(_fill_observation)
_fill_observation_parallel = njit(**FLAGS, parallel=True)(_renamed(_fill_observation, "_parallel"))
_bump_field_serial = njit(**FLAGS)(_bump_field)
_bump_field_parallel = njit(**FLAGS, parallel=True)(_renamed(_bump_field, "_parallel"))
_circle_target_serial = njit(**FLAGS)(_circle_target)
_circle_target_parallel = njit(**FLAGS, parallel=True)(_renamed(_circle_target, "_parallel"))
_nearest_k_serial = njit(**FLAGS)(_nearest_k)
_nearest_k_parallel = njit(**FLAGS, parallel=True)(_renamed(_nearest_k, "_parallel"))
_messages_serial = njit(**FLAGS)(_messages)
_messages_parallel = njit(**FLAGS, parallel=True)(_renamed(_messages, "_parallel"))
_received_serial = njit(**FLAGS)(_received)
_received_parallel = njit(**FLAGS, parallel=True)(_renamed(_received, "_parallel"))
_circle_world_step_serial = njit(**FLAGS)(_circle_world_step)
_circle_world_step_parallel = njit(**FLAGS, parallel=True)(_renamed(_circle_world_step, "_parallel"))


def bump_field(points, centres, sigma, weights, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """``C`` ``(E, K)`` and ``grad C`` ``(E, K, dim)`` by :func:`_bump_field`."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, dim = points.shape
    c = np.empty((e, k))
    grad = np.empty((e, k, dim))
    _pick(_bump_field_serial, _bump_field_parallel, e, k)(
        points,
        centres,
        sigma,
        weights,
        float(offset),
        c,
        grad,
    )
    return c, grad


def _pick(serial, parallel, e: int, k: int):
    return parallel if e * k >= PARALLEL_THRESHOLD and e > 1 else serial


def circle_target(points, centre, radius, centres, sigma, weights, offset: float):
    """Level, level gradient, nearest point, distance and tangent of the circle/sphere target."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, dim = points.shape
    level = np.empty((e, k))
    level_grad = np.empty((e, k, dim))
    nearest = np.empty((e, k, dim))
    distance = np.empty((e, k))
    tangent = np.empty((e, k, dim))
    _pick(_circle_target_serial, _circle_target_parallel, e, k)(
        points,
        np.ascontiguousarray(centre, dtype=np.float64),
        radius,
        centres,
        sigma,
        weights,
        float(offset),
        level,
        level_grad,
        nearest,
        distance,
        tangent,
    )
    return level, level_grad, nearest, distance, tangent


def nearest_k(positions, alive, k: int, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Indices and distances ``(E, N, k)`` of the ``k`` nearest living agents within ``radius``."""
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    e, n, _ = positions.shape
    idx = np.empty((e, n, k), dtype=np.int64)
    dist = np.empty((e, n, k))
    _pick(_nearest_k_serial, _nearest_k_parallel, e, n)(positions, np.ascontiguousarray(alive), float(radius), idx, dist)
    return idx, dist


def euler_step(positions, velocity, alive, v_max: float, dt: float, domain_radius: float):
    """Advance ``positions`` in place; returns displacement, speed-clipped and outside flags."""
    e, n, dim = positions.shape
    displacement = np.empty((e, n, dim))
    clipped = np.empty((e, n), dtype=np.bool_)
    outside = np.empty((e, n), dtype=np.bool_)
    _pick(_euler_step_serial, _euler_step_parallel, e, n)(
        positions, np.ascontiguousarray(velocity, dtype=np.float64), alive,
        float(v_max), float(dt), float(domain_radius), displacement, clipped, outside,
    )
    return displacement, clipped, outside


def fill_observation(out, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                     prox_idx, prox_mask, curve_nearest, curve_tangent, offsets) -> None:
    """Fill ``out`` ``(E, N, D)`` float32 in place by :func:`_fill_observation`."""
    e, n, _ = positions.shape
    _pick(_fill_observation_serial, _fill_observation_parallel, e, n)(
        out, positions, alive, c, grad_c, level, level_grad,
        np.ascontiguousarray(link_idx), np.ascontiguousarray(link_mask),
        np.ascontiguousarray(prox_idx), np.ascontiguousarray(prox_mask),
        curve_nearest, curve_tangent, offsets,
    )


def messages(positions, link_idx, link_mask, sensed_c, draws, loss: float, fresh, rel, c, age, source) -> None:
    """Update the message buffers ``rel, c, age, source`` in place by :func:`_messages_env`."""
    e, n, _ = positions.shape
    _pick(_messages_serial, _messages_parallel, e, n)(
        positions, np.ascontiguousarray(link_idx), np.ascontiguousarray(link_mask),
        np.ascontiguousarray(sensed_c, dtype=np.float64), draws, float(loss), np.ascontiguousarray(fresh),
        rel, c, age, source,
    )


def received(obs, alive, rel, c, age, o_rel: int, o_c: int, o_age: int) -> None:
    """Write the message buffers ``rel, c, age`` into the link blocks of ``obs`` in place, by
    :func:`_received_env`."""
    e, n, _ = obs.shape
    _pick(_received_serial, _received_parallel, e, n)(obs, alive, rel, c, age, o_rel, o_c, o_age)


def reward_terms(displacement, tangent, relative_error, nearest_distance, alive, cfg):
    """``(error, progress, collision, total)``, each ``(E, N)``, with the weights of ``cfg``."""
    e, n, _ = displacement.shape
    out = [np.empty((e, n)) for _ in range(4)]
    _pick(_reward_terms_serial, _reward_terms_parallel, e, n)(
        displacement, np.ascontiguousarray(tangent), np.ascontiguousarray(relative_error),
        np.ascontiguousarray(nearest_distance).reshape(e, n, 1), alive, float(cfg.dt), float(cfg.progress_speed),
        float(cfg.progress_band), float(cfg.min_distance), float(cfg.w_error), float(cfg.w_progress),
        float(cfg.w_collision), *out,
    )
    return tuple(out)


def step_params(cfg) -> np.ndarray:
    """The scalars of a step of :func:`_circle_world_step` from a ``WorldConfig``, as one array
    (one argument to pass instead of twelve)."""
    return np.array([
        cfg.v_max, cfg.dt, cfg.domain_radius, 0.0, cfg.sensing_radius, cfg.progress_speed,
        cfg.progress_band, cfg.min_distance, cfg.w_error, cfg.w_progress, cfg.w_collision, cfg.max_cycles,
    ], dtype=np.float64)


#: The names of the rows of the output blocks of :func:`_circle_world_step`.
STEP_BLOCKS = (
    ("was_alive", "clipped", "outside", "failed"),
    ("c", "level", "distance", "relative_error", "error", "progress", "collision", "total"),
    ("displacement", "grad_c", "level_grad", "nearest", "tangent"),
)


def circle_world_step(positions, velocity, alive, params, field_arrays, target_centre, target_radius,
                      old_tangent, link_idx, link_mask, k: int, obs_k: int, offsets, obs_size: int,
                      noise_c, noise_g, fail_pre, t, steps) -> tuple:
    """One fused step by :func:`_circle_world_step`; ``positions``, ``alive`` and the clock ``t``
    and ``steps`` (``(E,)`` each) are updated in place. ``params`` comes from :func:`step_params`
    with the field's offset in slot 3;
    ``field_arrays`` is ``(centres, sigma, weights)`` at the new time; ``k`` proximity slots are
    searched, the first ``obs_k`` observed; ``noise_c`` ``(E, N)`` and ``noise_g`` ``(E, N, dim)``
    (or None) are added to what the agents observe; ``fail_pre`` ``(E, N)`` (or None) marks the
    agents that fail this step.

    Returns ``(removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c,
    sensed_g, obs)``: the number of agents removed, the envs at ``max_cycles``, the blocks of
    :data:`STEP_BLOCKS` (each row a C-contiguous array) and the other outputs (``sensed_*`` are
    ``c`` and ``grad_c`` themselves without noise).
    """
    e, n, dim = positions.shape
    flags = np.empty((4, e, n), np.bool_)
    scalars = np.empty((8, e, n))
    vectors = np.empty((5, e, n, dim))
    prox_idx = np.empty((e, n, k), np.int64)
    prox_dist = np.empty((e, n, k))
    prox_mask = np.empty((e, n, k), np.bool_)
    obs = np.empty((e, n, obs_size), np.float32)
    sensed_c = scalars[0] if noise_c is None else np.empty((e, n))
    sensed_g = vectors[1] if noise_g is None else np.empty((e, n, dim))
    truncated = np.empty(e, np.bool_)
    removed = _pick(_circle_world_step_serial, _circle_world_step_parallel, e, n)(
        positions, velocity, alive, params, *field_arrays, target_centre, target_radius,
        old_tangent, link_idx, link_mask, obs_k, offsets,
        _NO_NOISE_C if noise_c is None else noise_c, _NO_NOISE_G if noise_g is None else noise_g,
        _NO_FAILURES if fail_pre is None else fail_pre,
        t, steps, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs,
    )
    return removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs


_NO_NOISE_C = np.zeros((0, 0))
_NO_NOISE_G = np.zeros((0, 0, 0))
_NO_FAILURES = np.zeros((0, 0), np.bool_)
