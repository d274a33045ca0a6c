"""Reward terms."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from swarm_env.kernels.build import FLAGS, pick, serial_and_parallel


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


def _reward_terms(displacement, tangent, relative_error, nearest_distance, alive, dt, progress_speed,
                  progress_band, min_distance, w_error, w_progress, w_collision,
                  error, progress, collision, total):  # pragma: no cover - compiled
    """:func:`_reward_env` for every env; ``nearest_distance`` is ``(E, N, >= 1)``, slot 0 read."""
    for e in prange(displacement.shape[0]):
        _reward_env(displacement, tangent, relative_error, nearest_distance, alive, e, dt, progress_speed,
                    progress_band, min_distance, w_error, w_progress, w_collision,
                    error, progress, collision, total)


_reward_terms_serial, _reward_terms_parallel = serial_and_parallel(_reward_terms)


def reward_terms(displacement, tangent, relative_error, nearest_distance, alive, cfg):
    """``(error, progress, collision, total)``, each ``(E, N)``, with the weights of ``cfg``."""
    e, n, _ = displacement.shape
    out = [np.empty((e, n)) for _ in range(4)]
    pick(_reward_terms_serial, _reward_terms_parallel, e, n)(
        displacement, np.ascontiguousarray(tangent), np.ascontiguousarray(relative_error),
        np.ascontiguousarray(nearest_distance).reshape(e, n, 1), alive, float(cfg.dt), float(cfg.progress_speed),
        float(cfg.progress_band), float(cfg.min_distance), float(cfg.w_error), float(cfg.w_progress),
        float(cfg.w_collision), *out,
    )
    return tuple(out)
