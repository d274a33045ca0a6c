"""The fused step."""
from __future__ import annotations

import numpy as np
from numba import prange

from swarm_env.kernels.build import pick, serial_and_parallel
from swarm_env.kernels.dynamics import _euler_env
from swarm_env.kernels.neighbours import _nearest_k_env
from swarm_env.kernels.observation import _fill_env
from swarm_env.kernels.rewards import _reward_env
from swarm_env.kernels.sensing import _sense_env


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


#: The names of the rows of the output blocks of :func:`_circle_world_step`.
STEP_BLOCKS = (
    ("was_alive", "clipped", "outside", "failed"),
    ("c", "level", "distance", "relative_error", "error", "progress", "collision", "total"),
    ("displacement", "grad_c", "level_grad", "nearest", "tangent"),
)


_NO_NOISE_C = np.zeros((0, 0))


_NO_NOISE_G = np.zeros((0, 0, 0))


_NO_FAILURES = np.zeros((0, 0), np.bool_)


_circle_world_step_serial, _circle_world_step_parallel = serial_and_parallel(_circle_world_step)


def step_params(cfg) -> np.ndarray:
    """The scalars of a step of :func:`_circle_world_step` from a ``WorldConfig``, as one array
    (one argument to pass instead of twelve)."""
    return np.array([
        cfg.v_max, cfg.dt, cfg.domain_radius, 0.0, cfg.sensing_radius, cfg.progress_speed,
        cfg.progress_band, cfg.min_distance, cfg.w_error, cfg.w_progress, cfg.w_collision, cfg.max_cycles,
    ], dtype=np.float64)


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
    removed = pick(_circle_world_step_serial, _circle_world_step_parallel, e, n)(
        positions, velocity, alive, params, *field_arrays, target_centre, target_radius,
        old_tangent, link_idx, link_mask, obs_k, offsets,
        _NO_NOISE_C if noise_c is None else noise_c, _NO_NOISE_G if noise_g is None else noise_g,
        _NO_FAILURES if fail_pre is None else fail_pre,
        t, steps, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs,
    )
    return removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs
