"""Compiled inner loops (numba), one module per concern.

| module | holds |
| --- | --- |
| :mod:`~swarm_env.kernels.build` | the compile flags, the serial and parallel builds, which build runs |
| :mod:`~swarm_env.kernels.fastmath` | ``exp``, ``tanh`` and bit casts in plain arithmetic |
| :mod:`~swarm_env.kernels.sensing` | the field and the circle/sphere target |
| :mod:`~swarm_env.kernels.dynamics` | the speed clip and the forward-Euler step |
| :mod:`~swarm_env.kernels.neighbours` | the k nearest agents within the sensing radius |
| :mod:`~swarm_env.kernels.rewards` | the reward terms |
| :mod:`~swarm_env.kernels.observation` | the observation fill |
| :mod:`~swarm_env.kernels.faults` | the lossy-link buffer |
| :mod:`~swarm_env.kernels.step` | the fused step |
"""

from __future__ import annotations

from swarm_env.kernels.dynamics import all_finite, clip_scale, euler_step
from swarm_env.kernels.fastmath import _exp, _tanh
from swarm_env.kernels.faults import messages
from swarm_env.kernels.neighbours import CELL_LIST_THRESHOLD, nearest_k
from swarm_env.kernels.observation import fill_observation, received
from swarm_env.kernels.rewards import reward_terms
from swarm_env.kernels.sensing import bump_field, circle_target
from swarm_env.kernels.step import STEP_BLOCKS, circle_world_step, step_params

__all__ = [
    "CELL_LIST_THRESHOLD", "STEP_BLOCKS", "_exp", "_tanh", "all_finite", "bump_field", "circle_target",
    "circle_world_step", "clip_scale", "euler_step", "fill_observation", "messages", "nearest_k", "received",
    "reward_terms", "step_params",
]
