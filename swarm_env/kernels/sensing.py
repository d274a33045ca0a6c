"""Sensing: the concentration field at the agents, the circle/sphere target, the relative error.

| stage (per env) | batch kernel | computes | paper |
| --- | --- | --- | --- |
| :func:`_field_points` | | ``C = tanh(F - offset)`` and ``grad C`` at a batch of points | eqs. (confunction), (concfunction) |
| :func:`_sense_env` | :func:`bump_field`, :func:`circle_target` | the field at the agents and the circle/sphere target: ``C0``, ``grad C0``, nearest point, distance, tangent | Sections II and V |
| :func:`_relative_error_env` | :func:`relative_error` | distance to the boundary over its size | PAPER_NOTES item 8 |

The curve and level-set targets are numpy (:mod:`swarm_env.targets`) and take the staged path,
but for the level set of the carried puffs, whose stage is :mod:`swarm_env.kernels.carried`'s.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel
from swarm_env.kernels.fastmath import _exp, _tanh


@kernel(inline="always")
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


@kernel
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


@kernel
def _relative_error_env(distance, scale, e, out):  # pragma: no cover - compiled
    """``out = distance / scale`` for the agents of env ``e`` (``scale`` ``(E,)``: the boundary's
    size, e.g. the circle's radius)."""
    for i in range(distance.shape[1]):
        out[e, i] = distance[e, i] / scale[e]


@kernel
def _relative_error(distance, scale, out):  # pragma: no cover - compiled
    """:func:`_relative_error_env` for every env (serial: one division per agent)."""
    for e in range(distance.shape[0]):
        _relative_error_env(distance, scale, e, out)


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


_bump_field_serial, _bump_field_parallel = serial_and_parallel(_bump_field)
_circle_target_serial, _circle_target_parallel = serial_and_parallel(_circle_target)


def bump_field(points, centres, sigma, weights, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """``C`` ``(E, K)`` and ``grad C`` ``(E, K, dim)`` by :func:`_bump_field`."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, dim = points.shape
    c = np.empty((e, k))
    grad = np.empty((e, k, dim))
    pick(_bump_field_serial, _bump_field_parallel, e, k)(
        points,
        centres,
        sigma,
        weights,
        float(offset),
        c,
        grad,
    )
    return c, grad


def circle_target(points, centre, radius, centres, sigma, weights, offset: float):
    """Level, level gradient, nearest point, distance and tangent of the circle/sphere target."""
    points = np.ascontiguousarray(points, dtype=np.float64)
    e, k, dim = points.shape
    level = np.empty((e, k))
    level_grad = np.empty((e, k, dim))
    nearest = np.empty((e, k, dim))
    distance = np.empty((e, k))
    tangent = np.empty((e, k, dim))
    pick(_circle_target_serial, _circle_target_parallel, e, k)(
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


def relative_error(distance: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``distance`` ``(E, N)`` over the boundary's size ``scale`` ``(E,)``, by :func:`_relative_error_env`."""
    distance = np.ascontiguousarray(distance, dtype=np.float64)
    out = np.empty(distance.shape)
    _relative_error(distance, np.ascontiguousarray(scale, dtype=np.float64), out)
    return out
