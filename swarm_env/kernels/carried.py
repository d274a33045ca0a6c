"""The carried field's compiled stages (:mod:`swarm_env.puffs`): the puffs at points, the level
set ``C = c0`` found from the agents, and the puffs' advance by a compiled flow.

| stage (per env) | batch kernel | computes |
| --- | --- | --- |
| :func:`_puff_field_env` | :func:`puff_field` | ``C = tanh(F - offset)`` and ``grad C`` of the puffs at a batch of points (:func:`_puff_points`) |
| :func:`_level_set_env` | :func:`puff_level_set` | Newton's projection onto ``C = c0`` (:class:`swarm_env.targets.LevelSetTarget`): nearest point, distance, unit tangent |
| :func:`_puff_sense_env` | (the fused step, :mod:`swarm_env.kernels.step`) | both at the agents, the level set from the agents' own evaluation |
| :func:`_advance_env` | :func:`advance_puffs` ``(rates, ...)`` | RK4 of every puff's centre and shape to a time, and the heights that keep its mass |
| :func:`double_gyre_rates` | | ``u`` and ``grad u`` of :class:`swarm_env.flows.DoubleGyre` at one point |

A flow has a compiled form when it names a compiled ``rates(x, y, t, params) -> (u, v, du/dx,
du/dy, dv/dx, dv/dy)`` (:meth:`swarm_env.flows.DoubleGyre.compiled`); :func:`advance_puffs`
builds the advance of each such ``rates`` on its first use. Other flows advance in numpy
(:meth:`swarm_env.puffs.PuffField.advance_numpy`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import prange

from swarm_env.kernels.build import DIGEST, FLAGS, kernel, pick, serial_and_parallel, with_globals
from swarm_env.kernels.fastmath import _exp, _tanh

_EPS = 1e-12  # as swarm_env.targets: below it a gradient or a step counts as zero

#: A puff farther than this (``d^T S^-1 d``) adds nothing: its share, below ``e^-600 = 3e-261``,
#: would only turn subnormal in the products that follow (a hundred times slower to compute).
_FAR = 600.0


@kernel(inline="always")
def _puff_points(px, py, npts, cx, cy, i00, i01, i11, w, n_puffs, offset, c, g0, g1):  # pragma: no cover
    """``C = tanh(F - offset)``, ``F = sum_m w_m exp(-d^T S_m^-1 d)``, ``d = x - c_m``, and
    ``grad C = (1 - C^2) sum_m -2 w_m exp(...) S_m^-1 d`` at the ``npts`` points ``(px, py)``,
    into ``c``, ``g0``, ``g1``. The puffs are given by their centres ``(cx, cy)``, the entries
    ``i00, i01, i11`` of ``S_m^-1`` and their heights ``w``, the first ``n_puffs`` of each array.
    As :func:`swarm_env.kernels.sensing._field_points`, the loop over points is innermost (it runs
    on vectors of points) and the puffs are summed in order."""
    for q in range(npts):
        c[q] = 0.0
        g0[q] = 0.0
        g1[q] = 0.0
    for m in range(n_puffs):
        wm, a, b, d, x0, y0 = w[m], i00[m], i01[m], i11[m], cx[m], cy[m]
        for q in range(npts):
            dx = px[q] - x0
            dy = py[q] - y0
            sx = a * dx + b * dy
            sy = b * dx + d * dy
            quad = dx * sx + dy * sy
            bump = wm * _exp(-quad) if quad < _FAR else 0.0
            c[q] += bump
            g0[q] -= 2.0 * bump * sx
            g1[q] -= 2.0 * bump * sy
    for q in range(npts):
        cq = _tanh(c[q] - offset)
        s = 1.0 - cq * cq
        c[q] = cq
        g0[q] *= s
        g1[q] *= s


@kernel(inline="always")
def _puffs_of_env(centres, shapes, heights, e, cx, cy, i00, i01, i11, w):  # pragma: no cover - compiled
    """The puffs of env ``e`` with a height (zero heights are padding) into the arrays of
    :func:`_puff_points`; returns their number."""
    n = 0
    for m in range(centres.shape[1]):
        if heights[e, m] == 0.0:
            continue
        a, b, d = shapes[e, m, 0, 0], shapes[e, m, 0, 1], shapes[e, m, 1, 1]
        det = a * d - b * b
        cx[n], cy[n], i00[n], i01[n], i11[n], w[n] = centres[e, m, 0], centres[e, m, 1], d / det, -b / det, a / det, heights[e, m]
        n += 1
    return n


#: The march of :func:`_march` takes at most this many steps of ``max_step``.
_MARCH_STEPS = 64
#: :func:`_crossing` bisects a bracket down to ``max_step / 2**_BISECTIONS``, before its Newton finish.
_BISECTIONS = 8
#: A last Newton step longer than this leaves a point lost (:func:`_newton_from`): not converged.
_CONVERGED = 1e-4
#: Newton steps more, uncut, for a point whose steps neither were cut nor met a flat field but did
#: not converge (:func:`_newton_from`).
_EXTRA_STEPS = 6
#: How many of the nearest puff centres inside the level set a lost point tries (:func:`_newton_from`).
_CENTRES = 3
#: Rounds of :func:`_slide` from a crossing towards the nearest point.
_SLIDES = 6


@kernel(inline="always")
def _c_at(x, y, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset):  # pragma: no cover
    """``C`` and ``grad C`` at one point, through the one-point buffers ``one_*``."""
    one_x[0], one_y[0] = x, y
    _puff_points(one_x, one_y, 1, cx, cy, i00, i01, i11, w, n_puffs, offset, one_c, one_g0, one_g1)
    return one_c[0], one_g0[0], one_g1[0]


@kernel(inline="always")
def _march(x0, y0, side, dx, dy, c0, max_step, cx, cy, i00, i01, i11, w, n_puffs, offset,
           one_x, one_y, one_c, one_g0, one_g1):  # pragma: no cover - compiled
    """A bracket of ``C = c0`` on the ray from ``(x0, y0)`` along the unit ``(dx, dy)``: steps of
    ``max_step`` until ``C - c0`` leaves the sign ``side`` it has at the start (at most
    :data:`_MARCH_STEPS` of them). Returns ``(found, ax, ay, bx, by)``, ``a`` on the start's side."""
    ax, ay = x0, y0
    for _ in range(_MARCH_STEPS):
        bx, by = ax + dx * max_step, ay + dy * max_step
        cb, _g0, _g1 = _c_at(bx, by, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
        if (cb - c0) * side <= 0.0:
            return True, ax, ay, bx, by
        ax, ay = bx, by
    return False, ax, ay, ax, ay


@kernel(inline="always")
def _crossing(ax, ay, bx, by, side, c0, max_step, cx, cy, i00, i01, i11, w, n_puffs, offset,
              one_x, one_y, one_c, one_g0, one_g1):  # pragma: no cover - compiled
    """The point of ``C = c0`` in the bracket ``[a, b]`` (``C - c0`` has the sign ``side`` at
    ``a``, not at ``b``): bisection steps until the bracket is shorter than ``max_step /
    2**_BISECTIONS``, then up to three Newton steps, each kept only if it brings ``C`` nearer to
    ``c0``."""
    tol2 = (max_step * 0.5**_BISECTIONS) ** 2
    for _ in range(60):
        if (bx - ax) ** 2 + (by - ay) ** 2 <= tol2:
            break
        mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
        cm, _g0, _g1 = _c_at(mx, my, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
        if (cm - c0) * side > 0.0:
            ax, ay = mx, my
        else:
            bx, by = mx, my
    px, py = 0.5 * (ax + bx), 0.5 * (ay + by)
    cp, g0, g1 = _c_at(px, py, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
    for _ in range(3):  # Newton steps, each kept only if it brings C nearer to c0
        g2 = g0 * g0 + g1 * g1
        if g2 <= _EPS:
            break
        qx, qy = px - (cp - c0) * g0 / g2, py - (cp - c0) * g1 / g2
        cq, h0, h1 = _c_at(qx, qy, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
        if abs(cq - c0) >= abs(cp - c0):
            break
        px, py, cp, g0, g1 = qx, qy, cq, h0, h1
    return px, py


@kernel(inline="always")
def _slide(x0, y0, px, py, c0, max_step, cx, cy, i00, i01, i11, w, n_puffs, offset,
           one_x, one_y, one_c, one_g0, one_g1):  # pragma: no cover - compiled
    """From a point ``p`` of ``C = c0``, towards the nearest one to ``(x0, y0)``: each of
    :data:`_SLIDES` rounds moves ``p`` along its tangent by the projection of ``x0 - p`` on it
    (at most ``max_step``), then back onto the level set by Newton steps, and keeps the move only if
    it lands on the level set (``|C - c0| < 1e-9``) nearer to ``x0``."""
    best = (x0 - px) ** 2 + (y0 - py) ** 2
    for _ in range(_SLIDES):
        cp, g0, g1 = _c_at(px, py, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
        gn = math.sqrt(g0 * g0 + g1 * g1)
        if gn * gn <= _EPS:
            break
        tx, ty = -g1 / gn, g0 / gn
        along = (x0 - px) * tx + (y0 - py) * ty
        along = max(-max_step, min(max_step, along))
        qx, qy = px + along * tx, py + along * ty
        for _k in range(3):
            cq, h0, h1 = _c_at(qx, qy, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
            h2 = h0 * h0 + h1 * h1
            if h2 <= _EPS:
                break
            qx, qy = qx - (cq - c0) * h0 / h2, qy - (cq - c0) * h1 / h2
        cq, _h0, _h1 = _c_at(qx, qy, one_x, one_y, one_c, one_g0, one_g1, cx, cy, i00, i01, i11, w, n_puffs, offset)
        d2 = (x0 - qx) ** 2 + (y0 - qy) ** 2
        if abs(cq - c0) < 1e-9 and d2 < best:
            best, px, py = d2, qx, qy
        else:
            break
    return px, py


@kernel(inline="always")
def _kth_nearest_inside(x, y, k, cx, cy, inside, n_puffs):  # pragma: no cover - compiled
    """``(found, x, y)`` of the ``k``-th nearest (1: the nearest) puff centre marked ``inside``."""
    last = -1.0  # the distance of the (k-1)-th, ties broken by index through ``taken``
    taken = -1
    bx, by = x, y
    for _k in range(k):
        best, pick_m = np.inf, -1
        for m in range(n_puffs):
            if not inside[m]:
                continue
            d2 = (cx[m] - x) ** 2 + (cy[m] - y) ** 2
            if (d2 > last or (d2 == last and m > taken)) and d2 < best:
                best, pick_m = d2, m
        if pick_m < 0:
            return False, x, y
        last, taken = best, pick_m
        bx, by = cx[pick_m], cy[pick_m]
    return True, bx, by


@kernel(fastmath=False)  # no FMA contraction: the same bits whichever caller compiled it, cached or not
def _find_lost(px, py, x0, y0, g0, g1, n, side, dirx, diry, lost, far, cx, cy, i00, i01, i11, w, n_puffs, offset, c0,
               max_step):  # pragma: no cover - compiled
    """The nearest points of the lost points of :func:`_newton_from` (its docstring), into ``px``,
    ``py`` and their gradients into ``g0``, ``g1``; ``side``, ``dirx``, ``diry``: the sign of
    ``C - c0`` and the unit Newton direction at each start, ``lost`` and ``far``: its flags."""
    any_far = False
    one = np.empty((5, 1))  # the one-point buffers of _c_at
    for q in range(n):  # not converged, but neither cut nor flat: more Newton steps, uncut
        if not lost[q] or far[q]:
            continue
        x, y = px[q], py[q]
        far[q] = True
        for _k in range(_EXTRA_STEPS):
            cq, h0, h1 = _c_at(x, y, one[0], one[1], one[2], one[3], one[4], cx, cy, i00, i01, i11, w, n_puffs,
                               offset)
            h2 = h0 * h0 + h1 * h1
            if h2 <= _EPS:
                break
            sx, sy = (cq - c0) * h0 / h2, (cq - c0) * h1 / h2
            length = math.sqrt(sx * sx + sy * sy)
            if length > max_step:
                break
            x, y = x - sx, y - sy
            if length <= _CONVERGED:
                px[q], py[q], g0[q], g1[q], far[q] = x, y, h0, h1, False
                break
    for q in range(n):
        any_far = any_far or far[q]
    if not any_far:
        return
    inside_centre = np.empty(n_puffs, dtype=np.bool_)  # puff centres where C > c0: ends of a bracket
    for m in range(n_puffs):
        cm, _g0, _g1 = _c_at(cx[m], cy[m], one[0], one[1], one[2], one[3], one[4], cx, cy, i00, i01, i11, w,
                             n_puffs, offset)
        inside_centre[m] = cm > c0
    for q in range(n):
        if not far[q]:
            continue
        best, ray_found = np.inf, False
        # the brackets tried: the ray along the Newton direction, then, if it met none, the
        # segments to the _CENTRES nearest puff centres inside the level set (a point outside)
        for k in range(_CENTRES + 1):
            if k == 0:
                if dirx[q] == 0.0 and diry[q] == 0.0:
                    continue
                found, ax, ay, bx, by = _march(x0[q], y0[q], side[q], dirx[q], diry[q], c0, max_step, cx, cy, i00,
                                               i01, i11, w, n_puffs, offset, one[0], one[1], one[2], one[3], one[4])
                ray_found = found
            else:  # only where the ray met none (or the field is flat)
                found, ax, ay, bx, by = False, x0[q], y0[q], x0[q], y0[q]
                if side[q] < 0.0 and not ray_found:
                    found, bx, by = _kth_nearest_inside(x0[q], y0[q], k, cx, cy, inside_centre, n_puffs)
            if not found:
                continue
            fx, fy = _crossing(ax, ay, bx, by, side[q], c0, max_step, cx, cy, i00, i01, i11, w, n_puffs, offset,
                               one[0], one[1], one[2], one[3], one[4])
            fx, fy = _slide(x0[q], y0[q], fx, fy, c0, max_step, cx, cy, i00, i01, i11, w, n_puffs, offset,
                            one[0], one[1], one[2], one[3], one[4])
            d2 = (fx - x0[q]) ** 2 + (fy - y0[q]) ** 2
            if d2 < best:
                best, px[q], py[q] = d2, fx, fy
        if best < np.inf:
            _cq, g0[q], g1[q] = _c_at(px[q], py[q], one[0], one[1], one[2], one[3], one[4], cx, cy, i00, i01, i11,
                                      w, n_puffs, offset)

@kernel(inline="always")
def _newton_from(px, py, x0, y0, f, g0, g1, n, cx, cy, i00, i01, i11, w, n_puffs, offset, c0, newton_steps,
                 max_step, e, nearest, distance, tangent):  # pragma: no cover - compiled
    """The Newton steps of :func:`_level_set_env` from the ``n`` points ``(x0, y0)`` of env
    ``e``, whose ``C`` and ``grad C`` are in ``f``, ``g0``, ``g1`` (``px``, ``py``: the points
    again, stepped in place), over the puffs prepared by :func:`_puffs_of_env`; into ``nearest``,
    ``distance`` and ``tangent``.

    A point far from the level set is *lost* to the Newton steps: its last step was longer than
    :data:`_CONVERGED`, or the field is flat there (``|grad C|^2 <= 1e-12``, ``C != c0``: far outside
    a blob, ``C = tanh(-offset)`` to the last digit). Its nearest point is then a crossing of the
    level set (:func:`_crossing`), slid along the level set towards the point (:func:`_slide`):
    the one found on the ray along the first Newton direction (:func:`_march`), or, for a point
    outside where that ray meets none (or the field is flat), the nearest of those on the segments
    to the :data:`_CENTRES` nearest puff centres inside the level set. That point is on the level set, so its distance is at least the true one; the chord
    of capped steps, or zero where no step could be taken, was less. A lost point with no
    crossing found keeps the Newton steps' result. A lost point whose last step was neither cut
    nor flat first takes up to :data:`_EXTRA_STEPS` more Newton steps, uncut; it is done if they
    converge, and searched for as above if they do not."""
    side = np.empty(n)
    dirx = np.empty(n)
    diry = np.empty(n)
    lost = np.zeros(n, dtype=np.bool_)
    far = np.zeros(n, dtype=np.bool_)  # lost with the last step cut to max_step, or flat
    for q in range(n):
        side[q] = 1.0 if f[q] > c0 else -1.0
        gq = math.sqrt(g0[q] * g0[q] + g1[q] * g1[q])
        dirx[q], diry[q] = (-side[q] * g0[q] / gq, -side[q] * g1[q] / gq) if gq * gq > _EPS else (0.0, 0.0)
    for step in range(newton_steps):
        if step > 0:
            _puff_points(px, py, n, cx, cy, i00, i01, i11, w, n_puffs, offset, f, g0, g1)
        for q in range(n):
            g2 = g0[q] * g0[q] + g1[q] * g1[q]
            lost[q], far[q] = False, False
            if g2 > _EPS:
                k = (f[q] - c0) / g2
                sx, sy = k * g0[q], k * g1[q]
                length = math.sqrt(sx * sx + sy * sy)
                scale = min(1.0, max_step / max(length, _EPS))
                px[q] -= sx * scale
                py[q] -= sy * scale
                lost[q], far[q] = length > _CONVERGED, length > max_step
            elif f[q] != c0:
                lost[q], far[q] = True, True
    any_lost = False
    for q in range(n):
        any_lost = any_lost or lost[q]
    if any_lost:  # one compiled function, not inlined: the fused and the staged step take the same bits
        _find_lost(px, py, x0, y0, g0, g1, n, side, dirx, diry, lost, far, cx, cy, i00, i01, i11, w, n_puffs,
                   offset, c0, max_step)
    for q in range(n):
        nearest[e, q, 0], nearest[e, q, 1] = px[q], py[q]
        dx, dy = x0[q] - px[q], y0[q] - py[q]
        distance[e, q] = math.sqrt(dx * dx + dy * dy)
        norm = math.sqrt(g0[q] * g0[q] + g1[q] * g1[q])
        if norm > _EPS:
            tangent[e, q, 0], tangent[e, q, 1] = -g1[q] / norm, g0[q] / norm
        else:
            tangent[e, q, 0], tangent[e, q, 1] = 1.0, 0.0


@kernel(inline="always")
def _prepare_env(points, e, centres, shapes, heights):  # pragma: no cover - compiled
    """The buffers of :func:`_newton_from` for env ``e``: its points (twice), room for ``C`` and
    ``grad C``, and its puffs (:func:`_puffs_of_env`)."""
    n, m = points.shape[1], centres.shape[1]
    buf = np.empty((7, n))
    pbuf = np.empty((6, m))
    for q in range(n):
        buf[0, q] = buf[5, q] = points[e, q, 0]
        buf[1, q] = buf[6, q] = points[e, q, 1]
    n_puffs = _puffs_of_env(centres, shapes, heights, e, pbuf[0], pbuf[1], pbuf[2], pbuf[3], pbuf[4], pbuf[5])
    return buf, pbuf, n_puffs


@kernel
def _level_set_env(points, t, e, centres, shapes, heights, offset, c0, newton_steps, max_step,
                   known_points, known_t, known_c, known_g, nearest, distance, tangent):  # pragma: no cover - compiled
    """The level-set target of :class:`swarm_env.targets.LevelSetTarget` for the agents of env
    ``e``: ``newton_steps`` steps of ``x <- x - (C - c0) grad C / |grad C|^2`` from each point
    (each at most ``max_step`` long; none where ``|grad C|^2 <= 1e-12``), the distance from the
    point to where they end, and the unit tangent ``perp(grad C) / |grad C|`` where the last step
    starts (``(1, 0)`` where ``grad C`` vanishes): the field is evaluated ``newton_steps`` times,
    none of them at the end point. Where ``known_points`` and ``known_t`` are env ``e``'s points and
    time (the field was just evaluated there), ``C`` and ``grad C`` there are read from
    ``known_c`` and ``known_g`` instead of computed again."""
    n = points.shape[1]
    buf, pbuf, n_puffs = _prepare_env(points, e, centres, shapes, heights)
    px, py, f, g0, g1, x0, y0 = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5], buf[6]
    cx, cy, i00, i01, i11, w = pbuf[0], pbuf[1], pbuf[2], pbuf[3], pbuf[4], pbuf[5]
    known = known_t.shape[0] == points.shape[0] and known_points.shape[1] == n and known_t[e] == t[e]
    for q in range(n):
        if known and (known_points[e, q, 0] != px[q] or known_points[e, q, 1] != py[q]):
            known = False
    if known:
        for q in range(n):
            f[q], g0[q], g1[q] = known_c[e, q], known_g[e, q, 0], known_g[e, q, 1]
    else:
        _puff_points(px, py, n, cx, cy, i00, i01, i11, w, n_puffs, offset, f, g0, g1)
    _newton_from(px, py, x0, y0, f, g0, g1, n, cx, cy, i00, i01, i11, w, n_puffs, offset, c0, newton_steps, max_step,
                 e, nearest, distance, tangent)


@kernel(inline="always")
def _puff_field_env(points, centres, shapes, heights, offset, e, c_out, grad_out):  # pragma: no cover - compiled
    """:func:`_puff_points` at the points of env ``e``, into ``c_out[e]`` and ``grad_out[e]``;
    returns the buffers of :func:`_prepare_env`, ``C`` and ``grad C`` in their rows 2-4, from
    which :func:`_newton_from` can go on."""
    n = points.shape[1]
    buf, pbuf, n_puffs = _prepare_env(points, e, centres, shapes, heights)
    _puff_points(buf[0], buf[1], n, pbuf[0], pbuf[1], pbuf[2], pbuf[3], pbuf[4], pbuf[5], n_puffs, offset,
                 buf[2], buf[3], buf[4])
    for q in range(n):
        c_out[e, q], grad_out[e, q, 0], grad_out[e, q, 1] = buf[2, q], buf[3, q], buf[4, q]
    return buf, pbuf, n_puffs


@kernel(inline="always")
def _puff_sense_env(positions, t, e, offset, centres, shapes, heights, settings, scale, c, grad_c, level,
                    level_grad, nearest, distance, tangent):  # pragma: no cover - compiled
    """Stage 4 of the fused step's ``"puffs"`` schedule (:mod:`swarm_env.kernels.step`), for a
    carried field and a level-set target ``C = c0``, env ``e``: ``C`` and ``grad C`` at the agents
    (:func:`_puff_field_env`), ``C0 = c0`` and ``grad C0 = 0``, then the target's nearest point,
    distance and tangent by the Newton steps of :func:`_level_set_env` from that evaluation (the
    numbers of the staged path's :meth:`swarm_env.puffs.PuffField.evaluate` and ``level_set``,
    with the puffs prepared once). ``settings`` is ``(c0, newton_steps, max_step)``; ``scale``
    (the schedule's boundary size, read by the relative error) is not needed here."""
    buf, pbuf, n_puffs = _puff_field_env(positions, centres, shapes, heights, offset, e, c, grad_c)
    n = positions.shape[1]
    for q in range(n):
        level[e, q] = settings[0]
        level_grad[e, q, 0] = 0.0
        level_grad[e, q, 1] = 0.0
    _newton_from(buf[0], buf[1], buf[5], buf[6], buf[2], buf[3], buf[4], n, pbuf[0], pbuf[1], pbuf[2], pbuf[3],
                 pbuf[4], pbuf[5], n_puffs, offset, settings[0], int(settings[1]), settings[2], e, nearest, distance,
                 tangent)


def _puff_field(points, centres, shapes, heights, offset, c_out, grad_out):  # pragma: no cover - compiled
    """:func:`_puff_field_env` for every env."""
    for e in prange(points.shape[0]):
        _puff_field_env(points, centres, shapes, heights, offset, e, c_out, grad_out)


def _puff_level_set(points, t, centres, shapes, heights, offset, c0, newton_steps, max_step,
                    known_points, known_t, known_c, known_g, nearest, distance, tangent):  # pragma: no cover - compiled
    """:func:`_level_set_env` for every env."""
    for e in prange(points.shape[0]):
        _level_set_env(points, t, e, centres, shapes, heights, offset, c0, newton_steps, max_step,
                       known_points, known_t, known_c, known_g, nearest, distance, tangent)


_puff_field_serial, _puff_field_parallel = serial_and_parallel(_puff_field)
_puff_level_set_serial, _puff_level_set_parallel = serial_and_parallel(_puff_level_set)


def puff_field(points, centres, shapes, heights, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """``C`` ``(E, K)`` and ``grad C`` ``(E, K, 2)`` of the puffs (centres ``(E, M, 2)``, shapes
    ``(E, M, 2, 2)``, heights ``(E, M)``) at ``points`` ``(E, K, 2)``."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, _ = points.shape
    c, grad = np.empty((e, k)), np.empty((e, k, 2))
    pick(_puff_field_serial, _puff_field_parallel, e, k)(points, centres, shapes, heights, float(offset), c, grad)
    return c, grad


#: No known evaluation (:func:`puff_level_set`): arrays of no env.
NOT_KNOWN = (np.empty((0, 0, 2)), np.empty(0), np.empty((0, 0)), np.empty((0, 0, 2)))


def puff_level_set(points, t, centres, shapes, heights, offset: float, c0: float, newton_steps: int, max_step: float,
                   known: tuple = NOT_KNOWN):
    """Nearest point ``(E, K, 2)``, distance ``(E, K)`` and unit tangent ``(E, K, 2)`` of
    :func:`_level_set_env` at ``points`` ``(E, K, 2)`` and times ``t`` ``(E,)``; ``known``: the
    points, times, ``C`` and ``grad C`` of the field's last evaluation (or :data:`NOT_KNOWN`)."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, _ = points.shape
    nearest, distance, tangent = np.empty((e, k, 2)), np.empty((e, k)), np.empty((e, k, 2))
    pick(_puff_level_set_serial, _puff_level_set_parallel, e, k)(
        points, t, centres, shapes, heights, float(offset), float(c0), int(newton_steps), float(max_step), *known,
        nearest, distance, tangent,
    )
    return nearest, distance, tangent


# ---------------------------------------------------------------------------------- the advance
@kernel(inline="always")
def double_gyre_rates(x, y, t, params):  # pragma: no cover - compiled
    """``(u, v, du/dx, du/dy, dv/dx, dv/dy)`` of the double gyre of :mod:`swarm_env.flows` at
    ``(x, y)`` and time ``t``; ``params = (A, eps, omega)``."""
    amp, eps, omega = params[0], params[1], params[2]
    s = eps * math.sin(omega * t)
    f = s * x * x + (1.0 - 2.0 * s) * x
    fx = 2.0 * s * x + (1.0 - 2.0 * s)
    fxx = 2.0 * s
    sf, cf = math.sin(math.pi * f), math.cos(math.pi * f)
    sy, cy = math.sin(math.pi * y), math.cos(math.pi * y)
    pa, p2a = math.pi * amp, math.pi * math.pi * amp
    return (-pa * sf * cy, pa * cf * sy * fx,
            -p2a * cf * fx * cy, p2a * sf * sy,
            -p2a * sf * fx * fx * sy + pa * cf * sy * fxx, p2a * cf * cy * fx)


def _puff_rates(x, y, a, b, d, t, params, k4):  # pragma: no cover - compiled
    """``dc/dt = u(c)`` and ``dS/dt = J S + S J^T + 4 K I`` (``S = [[a, b], [b, d]]``, ``J =
    grad u(c)``, ``k4 = 4 K``) of one puff, by the flow's ``flow_rates`` (a global of each build)."""
    u, v, j00, j01, j10, j11 = flow_rates(x, y, t, params)  # noqa: F821 - set by advance_puffs
    return (u, v, 2.0 * (j00 * a + j01 * b) + k4, j00 * b + j01 * d + j10 * a + j11 * b,
            2.0 * (j10 * b + j11 * d) + k4)


def _advance_env(centres, shapes, heights, centres0, shapes0, weights0, t, t_to, max_step, k4, params, e):  # pragma: no cover
    """Env ``e``'s puffs from ``t[e]`` to ``t_to[e]`` by RK4 on substeps of at most ``max_step``
    (as :meth:`swarm_env.puffs.PuffField.advance_numpy`; padding, ``weights0 = 0``, stays), then
    the heights ``weights0 sqrt(det S0 / det S)``. A time before ``t[e]`` starts again from the
    state at ``t = 0``. Returns whether the state changed."""
    now = t[e]
    if t_to[e] < now - 1e-12:
        centres[e] = centres0[e]
        shapes[e] = shapes0[e]
        heights[e] = weights0[e]
        now = 0.0
    elif t_to[e] - now <= 1e-12:
        return 0
    while t_to[e] - now > 1e-12:
        h = min(t_to[e] - now, max_step)
        for m in range(centres.shape[1]):
            if weights0[e, m] == 0.0:
                continue
            x, y = centres[e, m, 0], centres[e, m, 1]
            a, b, d = shapes[e, m, 0, 0], shapes[e, m, 0, 1], shapes[e, m, 1, 1]
            r1 = puff_rates(x, y, a, b, d, now, params, k4)  # noqa: F821 - set by advance_puffs
            r2 = puff_rates(x + 0.5 * h * r1[0], y + 0.5 * h * r1[1], a + 0.5 * h * r1[2], b + 0.5 * h * r1[3],  # noqa: F821
                            d + 0.5 * h * r1[4], now + 0.5 * h, params, k4)
            r3 = puff_rates(x + 0.5 * h * r2[0], y + 0.5 * h * r2[1], a + 0.5 * h * r2[2], b + 0.5 * h * r2[3],  # noqa: F821
                            d + 0.5 * h * r2[4], now + 0.5 * h, params, k4)
            r4 = puff_rates(x + h * r3[0], y + h * r3[1], a + h * r3[2], b + h * r3[3], d + h * r3[4],  # noqa: F821
                            now + h, params, k4)
            centres[e, m, 0] = x + h / 6.0 * (r1[0] + 2.0 * r2[0] + 2.0 * r3[0] + r4[0])
            centres[e, m, 1] = y + h / 6.0 * (r1[1] + 2.0 * r2[1] + 2.0 * r3[1] + r4[1])
            shapes[e, m, 0, 0] = a + h / 6.0 * (r1[2] + 2.0 * r2[2] + 2.0 * r3[2] + r4[2])
            shapes[e, m, 0, 1] = shapes[e, m, 1, 0] = b + h / 6.0 * (r1[3] + 2.0 * r2[3] + 2.0 * r3[3] + r4[3])
            shapes[e, m, 1, 1] = d + h / 6.0 * (r1[4] + 2.0 * r2[4] + 2.0 * r3[4] + r4[4])
        now += h
    t[e] = now
    for m in range(centres.shape[1]):
        s0 = shapes0[e, m, 0, 0] * shapes0[e, m, 1, 1] - shapes0[e, m, 0, 1] * shapes0[e, m, 1, 0]
        s = shapes[e, m, 0, 0] * shapes[e, m, 1, 1] - shapes[e, m, 0, 1] * shapes[e, m, 1, 0]
        heights[e, m] = weights0[e, m] * math.sqrt(s0 / s) if weights0[e, m] != 0.0 else 0.0
    return 1


def _advance(centres, shapes, heights, centres0, shapes0, weights0, t, t_to, max_step, k4, params, shared):  # pragma: no cover
    """:func:`_advance_env` for every env; returns how many changed. With ``shared`` (every env
    holds the same puffs at ``t = 0``) an env whose clock and target time are env 0's takes env
    0's new state instead of integrating it again: envs stepped in lockstep have taken the same
    steps from the same state, so the bits are those it would compute."""
    t_first, to_first = t[0], t_to[0]
    first = advance_env(centres, shapes, heights, centres0, shapes0, weights0, t, t_to, max_step, k4, params, 0)  # noqa: F821
    changed = first  # a reduction: read only after the loop
    for e in prange(1, centres.shape[0]):
        if shared and t[e] == t_first and t_to[e] == to_first:
            if first:
                centres[e] = centres[0]
                shapes[e] = shapes[0]
                heights[e] = heights[0]
                t[e] = t[0]
                changed += 1
        else:
            changed += advance_env(centres, shapes, heights, centres0, shapes0, weights0, t, t_to, max_step, k4,  # noqa: F821
                                   params, e)
    return changed


_ADVANCES: dict[Callable, tuple[Callable, Callable]] = {}


def advance_puffs(rates: Callable, centres, *args) -> int:
    """The compiled advance :func:`_advance` ``(centres, shapes, heights, centres0, shapes0,
    weights0, t, t_to, max_step, 4 K, params, shared) -> changed`` (the state in place) for the
    compiled flow ``rates`` (a numba function), built on its first use. Only the flows of this
    module are cached on disk (numba's cache would not notice an edit of another module's
    ``rates``)."""
    if rates not in _ADVANCES:
        if not hasattr(rates, "py_func"):
            raise TypeError(f"a flow's compiled rates must be a numba function (numba.njit), got {rates!r}")
        ours = rates.py_func.__module__ == __name__
        tag = f"{rates.py_func.__name__}_{DIGEST}"
        # no FMA contraction: where the compiler fuses depends on the build, and the serial and
        # the parallel build (one env in lockstep, or all) must give the same bits
        flags = {**FLAGS, "fastmath": False, "cache": ours}
        from numba import njit

        puff_rates = njit(**flags, inline="always")(with_globals(_puff_rates, f"_puff_rates_{tag}", flow_rates=rates))
        env = njit(**flags, inline="always")(with_globals(_advance_env, f"_advance_env_{tag}", puff_rates=puff_rates))
        serial = njit(**flags)(with_globals(_advance, f"_advance_{tag}", advance_env=env))
        parallel = njit(**flags, parallel=True)(with_globals(_advance, f"_advance_{tag}_parallel", advance_env=env))
        _ADVANCES[rates] = (serial, parallel)
    serial, parallel = _ADVANCES[rates]
    return pick(serial, parallel, centres.shape[0], centres.shape[1])(centres, *args)
