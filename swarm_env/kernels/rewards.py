"""Rewards: the terms of :mod:`swarm_env.rewards` and their weighted sum.

| stage (per env) | batch kernel | computes |
| --- | --- | --- |
| :func:`_reward_env` | :func:`reward_terms` | ``error = -relative_error`` (``-error_scale log(1 + relative_error / error_scale)`` when ``error_scale > 0``); ``progress = clip(v_t / progress_speed, -1, 1) max(0, 1 - relative_error / progress_band)`` (with ``progress_peak``, ``v_t / progress_speed`` above 1 counts as ``2 - v_t / progress_speed``); ``collision = -1`` if the nearest agent is closer than ``min_distance`` (and ``-separation_weight (separation_distance - d) / (separation_distance - min_distance)`` for ``min_distance <= d < separation_distance``); ``total = w_error error + w_progress progress + w_collision collision + alive_bonus`` |
"""

from __future__ import annotations

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel
from swarm_env.kernels.records import PARAM


@kernel
def _reward_env(displacement, tangent, relative_error, nearest_distance, alive, e, params,
                error, progress, collision, total):  # pragma: no cover - compiled
    """The reward terms of the module table for every agent of env ``e`` (zero where ``alive``
    is False); ``v_t`` is the displacement along ``tangent`` over ``dt``, and the nearest
    distance is slot 0 of ``nearest_distance`` ``(E, N, >= 1)``."""
    dt, progress_speed, progress_band = params[PARAM.dt], params[PARAM.progress_speed], params[PARAM.progress_band]
    min_distance = params[PARAM.min_distance]
    w_error, w_progress, w_collision = params[PARAM.w_error], params[PARAM.w_progress], params[PARAM.w_collision]
    error_scale, separation = params[PARAM.error_scale], params[PARAM.separation_distance]
    alive_bonus, depth = params[PARAM.alive_bonus], params[PARAM.separation_weight]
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
        if params[PARAM.progress_peak] > 0.0 and speed > 1.0:
            speed = 2.0 - speed  # pays most at progress_speed, less beyond
        speed = min(1.0, max(-1.0, speed))
        gate = max(0.0, 1.0 - relative_error[e, i] / progress_band)
        if error_scale > 0.0:
            error[e, i] = -error_scale * np.log1p(relative_error[e, i] / error_scale)
        else:
            error[e, i] = -relative_error[e, i]
        progress[e, i] = speed * gate
        near = nearest_distance[e, i, 0]
        if near < min_distance:
            collision[e, i] = -1.0
        elif near < separation:
            collision[e, i] = -depth * ((separation - near) / (separation - min_distance))
        else:
            collision[e, i] = 0.0
        total[e, i] = w_error * error[e, i] + w_progress * progress[e, i] + w_collision * collision[e, i] + alive_bonus


def _reward_terms(displacement, tangent, relative_error, nearest_distance, alive, params,
                  error, progress, collision, total):  # pragma: no cover - compiled
    """:func:`_reward_env` for every env."""
    for e in prange(displacement.shape[0]):
        _reward_env(displacement, tangent, relative_error, nearest_distance, alive, e, params,
                    error, progress, collision, total)


_reward_terms_serial, _reward_terms_parallel = serial_and_parallel(_reward_terms)


def reward_terms(displacement: np.ndarray, tangent: np.ndarray, relative_error: np.ndarray,
                 nearest_distance: np.ndarray, alive: np.ndarray, params: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(error, progress, collision, total)``, each ``(E, N)``, by :func:`_reward_env`;
    ``nearest_distance`` is ``(E, N, k >= 1)`` (slot 0 read) and ``params`` comes from
    :func:`swarm_env.kernels.records.step_params`."""
    e, n, _ = displacement.shape
    out = [np.empty((e, n)) for _ in range(4)]
    pick(_reward_terms_serial, _reward_terms_parallel, e, n)(
        displacement, np.ascontiguousarray(tangent), np.ascontiguousarray(relative_error),
        np.ascontiguousarray(nearest_distance), alive, params, *out,
    )
    return tuple(out)
