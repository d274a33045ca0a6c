"""Compiled inner loops (numba), one module per concern.

| module | holds |
| --- | --- |
| :mod:`~swarm_env.kernels.build` | the compile flags, the serial and parallel builds, which build runs |
| :mod:`~swarm_env.kernels.records` | the named slots of the step's parameters, observation blocks and output blocks |
| :mod:`~swarm_env.kernels.fastmath` | ``exp``, ``tanh`` and bit casts in plain arithmetic |
| :mod:`~swarm_env.kernels.dynamics` | the speed clip and forward-Euler step; the clock |
| :mod:`~swarm_env.kernels.faults` | who is removed (left or failed), sensor noise, the lossy-link buffer |
| :mod:`~swarm_env.kernels.sensing` | the field, the circle/sphere target, the relative error |
| :mod:`~swarm_env.kernels.neighbours` | the k nearest agents within the sensing radius, and the mask |
| :mod:`~swarm_env.kernels.rewards` | the reward terms |
| :mod:`~swarm_env.kernels.observation` | the observation fill |
| :mod:`~swarm_env.kernels.step` | the fused schedule: all the stages, per env, in one pass |
| :mod:`~swarm_env.kernels.carried` | the carried field's puffs at points, their level set, their advance by a compiled flow |

Each stage is one compiled function of one env, ``_<stage>_env(..., e, ...)``, the only
implementation of what it computes. A step runs them on one of two schedules:

- fused (:func:`~swarm_env.kernels.step.fused_world_step`): one loop over envs calling every
  stage per env, for a bump field with a circle or sphere target, and for the carried puffs with
  a level-set target;
- staged (:meth:`swarm_env.world.World.step` with ``fused = False``, and every other target): each
  stage looped over all envs by its batch kernel (:func:`euler_step`, :func:`terminate`,
  :func:`clock`, :func:`bump_field`, :func:`circle_target`, :func:`relative_error`,
  :func:`nearest_k`, :func:`sensor_noise`, :func:`reward_terms`, :func:`fill_observation`), with
  the numpy targets of :mod:`swarm_env.targets` (curve, level set) in between; on it the carried
  field (:mod:`swarm_env.puffs`) calls its own compiled stages (:mod:`~swarm_env.kernels.carried`).

So the two give the same numbers, bit for bit (``tests/test_fused.py``), and a new fault or
observation block is written once, as a stage, and called from both schedules. The batch kernels
of the heavy stages have a serial and a parallel build (:mod:`~swarm_env.kernels.build`); all are
cached on disk, so only the first run on a machine pays the compile time.
"""

from __future__ import annotations

from swarm_env.kernels.dynamics import all_finite, clip_scale, clock, euler_step
from swarm_env.kernels.fastmath import _exp, _tanh
from swarm_env.kernels.faults import messages, sensor_noise, terminate
from swarm_env.kernels.neighbours import CELL_LIST_THRESHOLD, nearest_k
from swarm_env.kernels.observation import fill_observation, received
from swarm_env.kernels.records import BLOCK, FLAG, PARAM, SCALAR, VECTOR, ObservationBlocks, StepParams, step_params
from swarm_env.kernels.rewards import reward_terms
from swarm_env.kernels.sensing import bump_field, circle_target, relative_error
from swarm_env.kernels.step import SCHEDULES, STEP_BLOCKS, fused_world_step

__all__ = [
    "BLOCK", "CELL_LIST_THRESHOLD", "FLAG", "PARAM", "SCALAR", "SCHEDULES", "STEP_BLOCKS", "VECTOR", "ObservationBlocks", "StepParams", "_exp", "_tanh",
    "all_finite", "bump_field", "circle_target", "clip_scale", "clock", "euler_step",
    "fill_observation", "fused_world_step", "messages", "nearest_k", "received", "relative_error", "reward_terms", "sensor_noise",
    "step_params", "terminate",
]
