"""Dynamics and the clock: the speed clip, the forward-Euler step, the step count.

| stage (per env) | batch kernel | computes | paper |
| --- | --- | --- | --- |
| :func:`_euler_env` | :func:`euler_step` | ``|v|`` clipped to ``v_max``, ``x <- x + dt v``; who left the ball of ``domain_radius`` | first-order kinematics of every law |
| :func:`_clock_env` | :func:`clock` | ``t <- t + dt``, ``steps <- steps + 1``, truncated at ``max_cycles`` | |

Also the input checks of the adapters: :func:`all_finite` and :func:`clip_scale`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel
from swarm_env.kernels.records import PARAM


@kernel
def _clip_scale(actions, scale, out):  # pragma: no cover - compiled
    """``out = clip(actions, -1, 1) * scale`` in one pass; NaN and infinities pass unclipped (an
    infinite command is an error to report, not a full-speed one to execute)."""
    flat = out.reshape(-1)
    for q, x in enumerate(actions.flat):
        flat[q] = (min(max(x, -1.0), 1.0) if math.isfinite(x) else x) * scale


@kernel
def _euler_env(positions, velocity, alive, e, params, displacement, clipped, outside):  # pragma: no cover
    """First-order kinematics of env ``e``: for each living agent clip ``|v|`` to ``v_max`` and
    take ``x <- x + dt v`` (forward Euler); flag those now farther than ``domain_radius`` from the
    origin. Dead agents get zero displacement."""
    v_max, dt, radius = params[PARAM.v_max], params[PARAM.dt], params[PARAM.domain_radius]
    r2max = radius * radius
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


@kernel
def _clock_env(t, steps, truncated, e, params):  # pragma: no cover - compiled
    """The clock of env ``e``: ``t += dt``, ``steps += 1``, ``truncated = steps >= max_cycles``."""
    t[e] += params[PARAM.dt]
    steps[e] += 1
    truncated[e] = steps[e] >= params[PARAM.max_cycles]


def _euler_step(positions, velocity, alive, params, displacement, clipped, outside):  # pragma: no cover - compiled
    """:func:`_euler_env` for every env."""
    for e in prange(positions.shape[0]):
        _euler_env(positions, velocity, alive, e, params, displacement, clipped, outside)


@kernel
def _clock(t, steps, truncated, params):  # pragma: no cover - compiled
    """:func:`_clock_env` for every env (serial: a few operations per env)."""
    for e in range(t.shape[0]):
        _clock_env(t, steps, truncated, e, params)


_euler_step_serial, _euler_step_parallel = serial_and_parallel(_euler_step)


@kernel
def all_finite(values) -> bool:  # pragma: no cover - compiled
    """True if no entry of the float array ``values`` is NaN or infinite, in one pass without a
    temporary (``np.isfinite(a).all()`` has numpy's overhead on a small array). ``x - x`` is 0 for
    a finite ``x`` and NaN otherwise; without an early exit the loop vectorises."""
    flat = values.ravel()
    ok = True
    for q in range(flat.size):
        x = flat[q]
        ok &= (x - x) == 0.0
    return ok


def clip_scale(actions, scale: float) -> np.ndarray:
    """``clip(actions, -1, 1) * scale`` as a new float64 array of the same shape, by
    :func:`_clip_scale` (non-finite entries are passed on, not clipped)."""
    actions = np.asarray(actions)
    if actions.dtype not in (np.float32, np.float64):
        actions = actions.astype(np.float64)  # one compiled version per dtype: keep to two
    out = np.empty(actions.shape)
    _clip_scale(actions, float(scale), out)
    return out


def euler_step(positions: np.ndarray, velocity: np.ndarray, alive: np.ndarray,
               params: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Advance ``positions`` in place by :func:`_euler_env` (``params`` of
    :func:`swarm_env.kernels.records.step_params`); returns the displacement, the speed-clipped
    and the outside flags."""
    e, n, dim = positions.shape
    displacement = np.empty((e, n, dim))
    clipped = np.empty((e, n), dtype=np.bool_)
    outside = np.empty((e, n), dtype=np.bool_)
    pick(_euler_step_serial, _euler_step_parallel, e, n)(
        positions, np.ascontiguousarray(velocity, dtype=np.float64), alive, params, displacement, clipped, outside,
    )
    return displacement, clipped, outside


def clock(t: np.ndarray, steps: np.ndarray, params: np.ndarray) -> np.ndarray:
    """Advance the clock ``t``, ``steps`` ``(E,)`` in place by :func:`_clock_env`; returns the
    envs truncated (``steps >= max_cycles``)."""
    truncated = np.empty(t.shape[0], np.bool_)
    _clock(t, steps, truncated, params)
    return truncated
