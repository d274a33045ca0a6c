"""Vector operators of the paper, on batched numpy arrays (any leading dimensions ``(...)``).

| function | paper | meaning |
| --- | --- | --- |
| :func:`perp` | eq. (1) (rateequations) | ``perp(a, b) = (-b, a)``: the quarter turn anticlockwise of a 2D vector |

The core (:mod:`swarm_env.targets`) and the laws (:mod:`baselines.laws`) both import them from
here, so each operator is written once.
"""

from __future__ import annotations

import numpy as np


def perp(v: np.ndarray) -> np.ndarray:
    """The paper's ``perp(a, b) = (-b, a)`` on the last axis (eq. (1)).

    Eq. (1) moves an agent along ``perp(grad C) / abs(grad C)``, the tangent of the level set of
    ``C`` through it; ``perp`` has no meaning in 3D.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``v`` | ``(..., 2)`` | 2D vectors |

    Returns ``(..., 2)``; a last axis other than 2 is a ``ValueError``.
    """
    if v.shape[-1] != 2:
        raise ValueError(f"perp is defined for 2D vectors (last axis of size 2), got shape {v.shape}")
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)
