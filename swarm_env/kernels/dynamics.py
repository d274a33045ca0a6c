"""Speed clip and forward-Euler step."""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from swarm_env.kernels.build import FLAGS, pick, serial_and_parallel


@njit(**FLAGS)
def _clip_scale(actions, scale, out):  # pragma: no cover - compiled
    """``out = clip(actions, -1, 1) * scale`` in one pass; NaN and infinities pass unclipped (an
    infinite command is an error to report, not a full-speed one to execute)."""
    flat = out.reshape(-1)
    for q, x in enumerate(actions.flat):
        flat[q] = (min(max(x, -1.0), 1.0) if math.isfinite(x) else x) * scale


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


def _euler_step(positions, velocity, alive, v_max, dt, domain_radius,
                displacement, clipped, outside):  # pragma: no cover - compiled
    """:func:`_euler_env` for every env."""
    r2max = domain_radius * domain_radius
    for e in prange(positions.shape[0]):
        _euler_env(positions, velocity, alive, e, v_max, dt, r2max, displacement, clipped, outside)


_euler_step_serial, _euler_step_parallel = serial_and_parallel(_euler_step)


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


def clip_scale(actions, scale: float) -> np.ndarray:
    """``clip(actions, -1, 1) * scale`` as a new float64 array of the same shape, by
    :func:`_clip_scale` (non-finite entries are passed on, not clipped)."""
    actions = np.asarray(actions)
    if actions.dtype not in (np.float32, np.float64):
        actions = actions.astype(np.float64)  # one compiled version per dtype: keep to two
    out = np.empty(actions.shape)
    _clip_scale(actions, float(scale), out)
    return out


def euler_step(positions, velocity, alive, v_max: float, dt: float, domain_radius: float):
    """Advance ``positions`` in place; returns displacement, speed-clipped and outside flags."""
    e, n, dim = positions.shape
    displacement = np.empty((e, n, dim))
    clipped = np.empty((e, n), dtype=np.bool_)
    outside = np.empty((e, n), dtype=np.bool_)
    pick(_euler_step_serial, _euler_step_parallel, e, n)(
        positions, np.ascontiguousarray(velocity, dtype=np.float64), alive,
        float(v_max), float(dt), float(domain_radius), displacement, clipped, outside,
    )
    return displacement, clipped, outside
