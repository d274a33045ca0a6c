"""Named records: the one declaration of every scalar a stage reads and every block a step writes.

A kernel reads ``params[PARAM.dt]`` or ``offsets[BLOCK.link_rel]``: the records below are
compile-time constants holding slot numbers, so the arrays passed in stay plain arrays (numba
types a plain array at a call in a fraction of the time it takes for a named tuple of
values, which at one env would be a tenth of a step) while nothing is positional by hand. A new
parameter, observation block or output row is one name added here.

| record | slots of | filled by |
| --- | --- | --- |
| :data:`PARAM` (:class:`StepParams`) | the float64 ``params`` array of the stages | :func:`step_params` from a ``WorldConfig`` |
| :data:`BLOCK` (:class:`ObservationBlocks`) | the int64 ``offsets`` array of the observation fill: start of each block, -1 if absent | :func:`swarm_env.observations.block_offsets` |
| :data:`FLAG` (:class:`StepFlags`) | the bool ``flags`` block ``(4, E, N)`` of the fused step | :func:`swarm_env.kernels.step.world_step` |
| :data:`SCALAR` (:class:`StepScalars`) | the float64 ``scalars`` block ``(8, E, N)`` | same |
| :data:`VECTOR` (:class:`StepVectors`) | the float64 ``vectors`` block ``(5, E, N, dim)`` | same |
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

#: The scalars of a step: ``WorldConfig`` fields of these names, and ``offset``, the field's.
StepParams = namedtuple(
    "StepParams",
    "v_max dt domain_radius offset sensing_radius progress_speed progress_band min_distance "
    "w_error w_progress w_collision max_cycles error_scale separation_distance alive_bonus progress_peak separation_weight",
)
PARAM = StepParams(*range(len(StepParams._fields)))

#: The blocks of the observation, in the order of :mod:`swarm_env.observations`.
ObservationBlocks = namedtuple(
    "ObservationBlocks",
    "C grad_C C0 grad_C0 link_rel link_C link_mask link_age curve_offset curve_tangent proximity_rel proximity_mask",
)
BLOCK = ObservationBlocks(*range(len(ObservationBlocks._fields)))

#: The rows of the output blocks of the fused step.
StepFlags = namedtuple("StepFlags", "was_alive clipped outside failed")
StepScalars = namedtuple("StepScalars", "c level distance relative_error error progress collision total")
StepVectors = namedtuple("StepVectors", "displacement grad_c level_grad nearest tangent")
FLAG = StepFlags(*range(len(StepFlags._fields)))
SCALAR = StepScalars(*range(len(StepScalars._fields)))
VECTOR = StepVectors(*range(len(StepVectors._fields)))


def step_params(config, offset: float = 0.0) -> np.ndarray:
    """The :class:`StepParams` of a ``WorldConfig`` (and the field's ``offset``) as a float64 array."""
    return np.array([offset if name == "offset" else getattr(config, name) for name in StepParams._fields], np.float64)
