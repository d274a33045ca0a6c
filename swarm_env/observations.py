"""The per-agent observation: what one vehicle senses and hears, with no absolute position.

| name | size | meaning |
| --- | --- | --- |
| ``C`` | 1 | concentration at the agent |
| ``grad_C`` | dim | its gradient |
| ``C0`` | 1 | target level at the agent's position |
| ``grad_C0`` | dim | its gradient (not with ``observe="paper"``) |
| ``link_rel`` | L * dim | (with links only, not topology ``none``) position of each linked agent relative to this one (ring, L = 4: ``i-2, i-1, i+1, i+2``; grid, L = 12 with the diagonals of the mixed ``s``-``r`` term: see :mod:`swarm_env.topology`) |
| ``link_C`` | L | ``C`` sensed by each linked agent |
| ``link_mask`` | L | 1 where the link is live |
| ``link_age`` | L | (with ``message_loss`` only) age in steps of the last message received on each link |
| ``curve_offset`` | dim | (curve targets only) vector to the nearest point of the target curve |
| ``curve_tangent`` | dim | (curve targets only) unit tangent of the curve there |
| ``proximity_rel`` | k * dim | relative positions of the ``k`` nearest agents (``proximity_k``, 4 by default) within ``sensing_radius``, nearest first |
| ``proximity_mask`` | k | 1 where that slot holds an agent |
| ``C_minus_C0`` | 1 | (with the target's ``observe_difference`` only, on in ``paper_2d_expanding``) ``C - C0``, subtracted in float64 before rounding |

Masked slots are zero. Each block is added by a scenario part (the field ``C``, the target
``C0`` and the curve blocks, the topology the link blocks, the faults ``link_age``, the sensing
the proximity blocks; :meth:`swarm_env.scenario.Scenario.observation_layout` orders them as in
this table, and a part's new block after them). The layout of an env is ``env.obs_layout``: a dict from these names to
slices of the flat float32 vector, so a policy reads ``obs[..., layout["grad_C"]]``.

This table is the one description of the observation: :func:`observation_table` hands it out,
the :mod:`swarm_env.boundary_v1` manual shows it, and the copy in the PettingZoo guide
(``docs/guides/pettingzoo-gymnasium-sb3.md``) is ``observation_table(markdown=True)``, checked by ``tests/test_observations.py``.

The curve fields follow the paper's assumption that "each agent has the position of the boundary"
(Section I): a point on the unit sphere is not enough to say where a curve on it lies.
"""

from __future__ import annotations

import re

import numpy as np

from swarm_env.kernels import ObservationBlocks, fill_observation

#: The blocks, in the order of the module table: declared once, in
#: :class:`swarm_env.kernels.ObservationBlocks` (the compiled fill reads their offsets by name).
BLOCKS: tuple[str, ...] = ObservationBlocks._fields


def observation_table(markdown: bool = False) -> str:
    """The module's table of observation blocks (name, size, meaning), as reStructuredText-style
    docstring text, or with ``markdown`` as plain Markdown (single backticks, no roles)."""
    if not __doc__:
        raise RuntimeError("the observation table lives in the module docstring, which python -OO strips")
    lines = __doc__.splitlines()
    start = lines.index("| name | size | meaning |")
    end = next((i for i in range(start, len(lines)) if not lines[i].startswith("|")), len(lines))
    table = "\n".join(lines[start:end])
    if markdown:
        table = re.sub(r":[a-z]+:`~?([^`]+)`", r"`\1`", table).replace("``", "`")
    return table




def layout_size(layout: dict[str, slice]) -> int:
    """The length of the flat observation vector of ``layout`` (name -> slice): the end of its
    last block."""
    return max(s.stop for s in layout.values())


def block_offsets(layout: dict[str, slice]) -> np.ndarray:
    """Start of each block of :data:`BLOCKS` in the flat vector, -1 where absent."""
    return np.array([layout[b].start if b in layout else -1 for b in BLOCKS], dtype=np.int64)


def build_observation(
    layout: dict[str, slice],
    *,
    positions: np.ndarray,
    alive: np.ndarray,
    c: np.ndarray,
    grad_c: np.ndarray,
    c0: np.ndarray,
    grad_c0: np.ndarray,
    link_idx: np.ndarray,
    link_mask: np.ndarray,
    prox_idx: np.ndarray,
    prox_mask: np.ndarray,
    curve_nearest: np.ndarray | None = None,
    curve_tangent: np.ndarray | None = None,
    offsets: np.ndarray | None = None,
    size: int | None = None,
) -> np.ndarray:
    """Fill the ``(E, N, D)`` float32 observation of every agent (zeros for dead agents).

    The loop is compiled (:func:`swarm_env.kernels.fill_observation`); ``offsets`` may be passed
    to skip recomputing :func:`block_offsets`, and ``size`` the vector's length.
    """
    e, n, dim = positions.shape
    obs = np.empty((e, n, layout_size(layout) if size is None else size), dtype=np.float32)
    empty = positions  # placeholder for the curve blocks when the layout has none (never read)
    fill_observation(
        obs, positions, alive, c, grad_c, c0, grad_c0, link_idx, link_mask, prox_idx, prox_mask,
        empty if curve_nearest is None else curve_nearest,
        empty if curve_tangent is None else curve_tangent,
        block_offsets(layout) if offsets is None else offsets,
    )
    return obs

