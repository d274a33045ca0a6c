"""The separation shield's rule, on what each agent senses (no framework import).

For every sensed neighbour, with ``u`` the unit vector towards it and ``d`` its distance, an
agent's speed towards it, ``v . u``, may be at most ``(d - keep) / (2 dt)``. A command that breaks
the rule loses the excess of ``v . u`` along ``u`` (:data:`SWEEPS` sweeps over the neighbours,
since removing an excess towards one may add some towards another); the rest passes unchanged.
Every agent runs the same rule, so no pair that both agents sense comes closer than ``keep`` after
a step (but for an agent squeezed between neighbours on opposite sides, and an opening command the
``v_max`` clip shortens; :mod:`agents.shield`). :mod:`agents.shield` puts it around any policy at evaluation;
:class:`swarm_env.vector.BoundaryVecEnv` (``shield=``) applies it inside the env, so that a policy
can be trained behind it. It is not in the paper (whose sparsing term, eq. (spars), is a soft
repulsion).
"""

from __future__ import annotations

from numbers import Real

import numpy as np

#: Sweeps over the neighbours.
SWEEPS = 3


def check_margin(margin: float) -> float:
    """``margin`` as a float; a TypeError if it is not a real number, a ValueError if it is not
    finite and >= 1."""
    if isinstance(margin, (bool, np.bool_)) or not isinstance(margin, Real):
        raise TypeError(f"the shield's margin must be a real number >= 1 (keep = margin * min_distance), "
                        f"got {type(margin).__name__} {margin!r}")
    if not (np.isfinite(margin) and margin >= 1.0):
        raise ValueError(f"the shield's margin must be a number >= 1 (keep = margin * min_distance), got {margin!r}")
    return float(margin)


def shield_velocities(v: np.ndarray, obs: np.ndarray, layout: dict[str, slice], keep: float, dt: float) -> np.ndarray:
    """World-frame commands ``v`` ``(..., dim)`` with the rule applied, read from world-layout
    observations ``obs`` ``(..., D)`` (their ``proximity_rel`` and ``proximity_mask`` blocks);
    returns a new float64 array. Shapes that do not fit the layout are a ValueError."""
    v = np.asarray(v)
    dim = layout["grad_C"].stop - layout["grad_C"].start if "grad_C" in layout else v.shape[-1]
    if v.shape != obs.shape[:-1] + (dim,):
        raise ValueError(f"the shield needs commands of shape {obs.shape[:-1] + (dim,)} (one {dim}-D velocity "
                         f"per observation row), got {v.shape}")
    v = np.array(v, dtype=np.float64, copy=True)
    rel = obs[..., layout["proximity_rel"]].reshape(obs.shape[:-1] + (-1, dim)).astype(np.float64)
    mask = obs[..., layout["proximity_mask"]] > 0
    d = np.linalg.norm(rel, axis=-1)
    seen = mask & (d > 0)
    u = np.where(seen[..., None], rel / np.where(seen, d, 1.0)[..., None], 0.0)  # (..., k, dim)
    allowed = np.where(seen, (d - keep) / (2.0 * dt), np.inf)
    for _ in range(SWEEPS):
        for k in range(rel.shape[-2]):
            excess = np.sum(v * u[..., k, :], axis=-1) - allowed[..., k]
            v -= np.where(excess > 0, excess, 0.0)[..., None] * u[..., k, :]
    return v
