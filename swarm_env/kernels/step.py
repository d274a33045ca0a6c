"""The fused schedule: every stage of a step, one env after another, in one compiled pass.

:func:`fused_world_step` runs, per env, the stages of the other modules in this order (the
staged schedule of :class:`swarm_env.world.World` runs the same stages, each over all envs, with
the numpy targets in between). Stage 4, the sensing, is the schedule's own (:data:`SCHEDULES`):
the bump field with a circle or sphere target, or the carried puffs with a level-set target.

| order | stage | module | computes | paper |
| --- | --- | --- | --- | --- |
| 1 | :func:`~swarm_env.kernels.dynamics._euler_env` | dynamics | speed clip to ``v_max``, ``x <- x + dt v`` | first-order kinematics |
| 2 | :func:`~swarm_env.kernels.faults._terminate_env` | faults | failures; agents outside or failed leave | |
| 3 | :func:`~swarm_env.kernels.dynamics._clock_env` | dynamics | ``t``, ``steps``, truncation | |
| 4 | :func:`~swarm_env.kernels.sensing._sense_env` (``"circle"``), :func:`~swarm_env.kernels.carried._puff_sense_env` (``"puffs"``) | sensing, carried | ``C``, ``grad C``; ``C0``, ``grad C0``, nearest point, distance, tangent | eqs. (confunction), (concfunction); Sections II, V |
| 5 | :func:`~swarm_env.kernels.sensing._relative_error_env` | sensing | distance over the radius | PAPER_NOTES item 8 |
| 6 | :func:`~swarm_env.kernels.neighbours._neighbours_env` | neighbours | k nearest within the sensing radius, and the mask | |
| 7 | :func:`~swarm_env.kernels.rewards._reward_env` | rewards | error, progress, collision, total | |
| 8 | :func:`~swarm_env.kernels.faults._noise_env` | faults | sensed ``C`` and ``grad C`` | |
| 9 | :func:`~swarm_env.kernels.observation._fill_env` | observation | the observation | |

Links (index arithmetic, :mod:`swarm_env.topology`) and the lossy-link buffer
(:func:`~swarm_env.kernels.faults.messages`, after the links are rebuilt) run around it, in Python.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel, with_globals
from swarm_env.kernels.carried import _puff_sense_env
from swarm_env.kernels.dynamics import _clock_env, _euler_env
from swarm_env.kernels.faults import NO_FAILURES, NO_NOISE_C, NO_NOISE_G, _noise_env, _terminate_env
from swarm_env.kernels.neighbours import _neighbours_env
from swarm_env.kernels.observation import _fill_env
from swarm_env.kernels.records import FLAG, PARAM, SCALAR, VECTOR, StepFlags, StepScalars, StepVectors
from swarm_env.kernels.rewards import _reward_env
from swarm_env.kernels.sensing import _relative_error_env, _sense_env

#: The names of the rows of the output blocks of :func:`fused_world_step`.
STEP_BLOCKS = (StepFlags._fields, StepScalars._fields, StepVectors._fields)


@kernel(inline="always")
def _circle_sense_env(positions, t, e, offset, centres, sigma, weights, target_centre, target_radius, c, grad_c,
                      level, level_grad, nearest, distance, tangent):  # pragma: no cover - compiled
    """Stage 4 of the ``"circle"`` schedule: the bump field and the circle or sphere target at the
    agents of env ``e`` (:func:`~swarm_env.kernels.sensing._sense_env`)."""
    _sense_env(positions, e, True, True, target_centre, target_radius, centres, sigma, weights, offset,
               c, grad_c, level, level_grad, nearest, distance, tangent)


def _world_step(positions, velocity, alive, t, steps, params, f1, f2, f3, f4, scale, old_tangent, link_idx,
                link_mask, obs_k, offsets, noise_c, noise_g, fail, truncated, flags, scalars, vectors, prox_idx,
                prox_dist, prox_mask, sensed_c, sensed_g, obs):  # pragma: no cover - compiled
    """The stages of the module table for every env (``prange``); returns the number of agents
    removed over all envs. ``sense_env`` (stage 4) is a global of each build (:data:`SCHEDULES`):
    it reads ``f1``-``f4`` and ``scale``, the boundary's size per env (``(E,)``), which is also what
    the relative error divides by. The arguments are plain arrays, not named tuples: numba types a
    tuple argument at every call, which at one env costs a tenth of a step; the names come from
    :mod:`swarm_env.kernels.records` instead (``params[PARAM.dt]``, ``flags[FLAG.failed]``)."""
    was_alive, clipped, outside, failed = flags[FLAG.was_alive], flags[FLAG.clipped], flags[FLAG.outside], flags[FLAG.failed]
    c, level, distance = scalars[SCALAR.c], scalars[SCALAR.level], scalars[SCALAR.distance]
    relative_error, error, progress = scalars[SCALAR.relative_error], scalars[SCALAR.error], scalars[SCALAR.progress]
    collision, total = scalars[SCALAR.collision], scalars[SCALAR.total]
    displacement, grad_c, level_grad = vectors[VECTOR.displacement], vectors[VECTOR.grad_c], vectors[VECTOR.level_grad]
    nearest, tangent = vectors[VECTOR.nearest], vectors[VECTOR.tangent]
    offset, sensing_radius = params[PARAM.offset], params[PARAM.sensing_radius]
    removed = 0
    for e in prange(positions.shape[0]):
        _euler_env(positions, velocity, alive, e, params, displacement, clipped, outside)
        removed += _terminate_env(alive, outside, fail, e, was_alive, failed)
        _clock_env(t, steps, truncated, e, params)
        sense_env(positions, t, e, offset, f1, f2, f3, f4, scale, c, grad_c, level, level_grad,  # noqa: F821 - injected
                  nearest, distance, tangent)
        _relative_error_env(distance, scale, e, relative_error)
        _neighbours_env(positions, alive, e, sensing_radius, prox_idx, prox_dist, prox_mask)
        _reward_env(displacement, old_tangent, relative_error, prox_dist, was_alive, e, params,
                    error, progress, collision, total)
        _noise_env(c, grad_c, noise_c, noise_g, e, sensed_c, sensed_g)
        _fill_env(obs, e, positions, alive, sensed_c, sensed_g, level, level_grad, link_idx, link_mask,
                  prox_idx, prox_mask, obs_k, nearest, tangent, offsets)
    return removed


#: The fused schedules by name: the serial and the parallel build of :func:`_world_step` with its
#: sensing stage.
SCHEDULES = {
    name: serial_and_parallel(with_globals(_world_step, f"_{name}_world_step", sense_env=sense))
    for name, sense in (("circle", _circle_sense_env), ("puffs", _puff_sense_env))
}
_N_FLAGS, _N_SCALARS, _N_VECTORS = len(FLAG), len(SCALAR), len(VECTOR)
_C, _GRAD_C = SCALAR.c, VECTOR.grad_c


def fused_world_step(schedule: str, positions, velocity, alive, t, steps, params, sense_arrays, scale,
                     old_tangent, link_idx, link_mask, k: int, obs_k: int, offsets, obs_size: int,
                     noise_c, noise_g, fail) -> tuple:
    """One fused step by the ``schedule`` of :data:`SCHEDULES`; ``positions``, ``alive`` and the
    clock ``t``, ``steps`` (``(E,)`` each) are updated in place.

    | argument | is |
    | --- | --- |
    | ``params`` | :func:`~swarm_env.kernels.records.step_params`, with the field's offset |
    | ``sense_arrays`` | ``"circle"``: ``(centres, sigma, weights, target_centre)`` of the bump field and the target at the new time; ``"puffs"``: ``(centres, shapes, heights, (c0, newton_steps, max_step))`` of the puffs at the new time and the level set |
    | ``scale`` | ``(E,)``: the boundary's size at the new time (the circle's radius; the level set's ``level_scale``) |
    | ``old_tangent`` | the target tangent of the last step (the progress reward is along it) |
    | ``link_idx``, ``link_mask`` | the links of the last step; rebuild and refill where agents left |
    | ``k``, ``obs_k`` | proximity slots searched (``>= 1``, for the collision term), and observed |
    | ``offsets``, ``obs_size`` | :func:`swarm_env.observations.block_offsets`, the observation's length |
    | ``noise_c``, ``noise_g`` | sensor noise ``(E, N)``, ``(E, N, dim)``, or None |
    | ``fail`` | ``(E, N)`` agents that fail this step if alive and inside, or None |

    Returns ``(removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask,
    sensed_c, sensed_g, obs)``: the number of agents removed, the envs at ``max_cycles``, the
    blocks of :data:`STEP_BLOCKS` and the other outputs (``sensed_*`` are the rows ``c`` and
    ``grad_c`` themselves without noise).
    """
    e, n, dim = positions.shape
    flags = np.empty((_N_FLAGS, e, n), np.bool_)
    scalars = np.empty((_N_SCALARS, e, n))
    vectors = np.empty((_N_VECTORS, e, n, dim))
    prox_idx = np.empty((e, n, k), np.int64)
    prox_dist = np.empty((e, n, k))
    prox_mask = np.empty((e, n, k), np.bool_)
    obs = np.empty((e, n, obs_size), np.float32)
    sensed_c = scalars[_C] if noise_c is None else np.empty((e, n))
    sensed_g = vectors[_GRAD_C] if noise_g is None else np.empty((e, n, dim))
    truncated = np.empty(e, np.bool_)
    removed = pick(*SCHEDULES[schedule], e, n)(
        positions, velocity, alive, t, steps, params, *sense_arrays, scale,
        old_tangent, link_idx, link_mask, obs_k, offsets,
        NO_NOISE_C if noise_c is None else noise_c, NO_NOISE_G if noise_g is None else noise_g,
        NO_FAILURES if fail is None else fail,
        truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs,
    )
    return removed, truncated, flags, scalars, vectors, prox_idx, prox_dist, prox_mask, sensed_c, sensed_g, obs
