"""The observation fill: each block of :mod:`swarm_env.observations` written from the step's arrays.

| stage (per env) | batch kernel | writes |
| --- | --- | --- |
| :func:`_fill_env` | :func:`fill_observation` | ``C``, ``grad_C`` (sensed), ``C0``, ``grad_C0``, the link blocks, the curve blocks, the proximity blocks; zeros for dead agents |
| :func:`_received_env` | :func:`received` | the link blocks from the lossy-link buffer (last received values, ``link_age``) |

Where each block starts is the int64 array ``offsets``, slot :data:`~swarm_env.kernels.records.BLOCK`
``.name`` for block ``name`` (-1 where absent): the names are declared once, in
:class:`~swarm_env.kernels.records.ObservationBlocks`.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel
from swarm_env.kernels.records import BLOCK


@kernel
def _fill_env(out, e, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
              prox_idx, prox_mask, k, curve_nearest, curve_tangent, offsets):  # pragma: no cover
    """Write the observation of every agent of env ``e`` (layout of :mod:`swarm_env.observations`);
    ``offsets`` holds the start of each block (slots of :data:`BLOCK`), -1 where a block is
    absent; the first ``k`` proximity slots are observed."""
    n, dim = positions.shape[1], positions.shape[2]
    n_links = link_idx.shape[2]
    o_c, o_gc, o_c0, o_gc0 = offsets[BLOCK.C], offsets[BLOCK.grad_C], offsets[BLOCK.C0], offsets[BLOCK.grad_C0]
    o_lrel, o_lc, o_lmask = offsets[BLOCK.link_rel], offsets[BLOCK.link_C], offsets[BLOCK.link_mask]
    o_coff, o_ctan = offsets[BLOCK.curve_offset], offsets[BLOCK.curve_tangent]
    o_prel, o_pmask = offsets[BLOCK.proximity_rel], offsets[BLOCK.proximity_mask]
    for i in range(n):
        if not alive[e, i]:
            for q in range(out.shape[2]):
                out[e, i, q] = 0.0
            continue
        # the agent's own position in locals: the compiler cannot tell that the stores to ``out``
        # leave ``positions`` alone, and would reload it after each one
        x0 = positions[e, i, 0]
        x1 = positions[e, i, 1]
        x2 = positions[e, i, 2] if dim == 3 else 0.0
        out[e, i, o_c] = c[e, i]
        out[e, i, o_c0] = level[e, i]
        for d in range(dim):
            out[e, i, o_gc + d] = grad_c[e, i, d]
            if o_gc0 >= 0:  # observe="paper" withholds grad_C0
                out[e, i, o_gc0 + d] = level_grad[e, i, d]
        if o_lrel >= 0:
            for slot in range(n_links):
                j = link_idx[e, i, slot]  # a valid index even where the slot is empty
                live = link_mask[e, i, slot]
                q = o_lrel + slot * dim
                r0 = positions[e, j, 0] - x0  # loaded in any case, so that the choices below are
                r1 = positions[e, j, 1] - x1  # selects, not branches (the masks are irregular)
                cj = c[e, j]
                out[e, i, q] = r0 if live else 0.0
                out[e, i, q + 1] = r1 if live else 0.0
                if dim == 3:
                    r2 = positions[e, j, 2] - x2
                    out[e, i, q + 2] = r2 if live else 0.0
                out[e, i, o_lc + slot] = cj if live else 0.0
                out[e, i, o_lmask + slot] = 1.0 if live else 0.0
        if o_coff >= 0:
            for d in range(dim):
                out[e, i, o_coff + d] = curve_nearest[e, i, d] - positions[e, i, d]
                out[e, i, o_ctan + d] = curve_tangent[e, i, d]
        if o_prel >= 0:
            for slot in range(k):
                j = prox_idx[e, i, slot]
                live = prox_mask[e, i, slot]
                q = o_prel + slot * dim
                r0 = positions[e, j, 0] - x0
                r1 = positions[e, j, 1] - x1
                out[e, i, q] = r0 if live else 0.0
                out[e, i, q + 1] = r1 if live else 0.0
                if dim == 3:
                    r2 = positions[e, j, 2] - x2
                    out[e, i, q + 2] = r2 if live else 0.0
                out[e, i, o_pmask + slot] = 1.0 if live else 0.0


@kernel
def _received_env(obs, e, alive, rel, c, age, offsets):  # pragma: no cover - compiled
    """Write the message buffer of env ``e`` into the blocks ``link_rel``, ``link_C`` and
    ``link_age`` of its observations: the last received relative positions, ``C`` and ages; zero
    for dead agents."""
    o_rel, o_c, o_age = offsets[BLOCK.link_rel], offsets[BLOCK.link_C], offsets[BLOCK.link_age]
    n_links, dim = rel.shape[2], rel.shape[3]
    for i in range(rel.shape[1]):
        live = alive[e, i]
        for slot in range(n_links):
            for d in range(dim):
                obs[e, i, o_rel + slot * dim + d] = rel[e, i, slot, d] if live else 0.0
            obs[e, i, o_c + slot] = c[e, i, slot] if live else 0.0
            obs[e, i, o_age + slot] = age[e, i, slot] if live else 0.0


def _fill_observation(out, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                      prox_idx, prox_mask, curve_nearest, curve_tangent, offsets):  # pragma: no cover
    """:func:`_fill_env` for every env."""
    k = prox_idx.shape[2]
    for e in prange(positions.shape[0]):
        _fill_env(out, e, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                  prox_idx, prox_mask, k, curve_nearest, curve_tangent, offsets)


def _received(obs, alive, rel, c, age, offsets):  # pragma: no cover - compiled
    """:func:`_received_env` for every env."""
    for e in prange(obs.shape[0]):
        _received_env(obs, e, alive, rel, c, age, offsets)


_fill_observation_serial, _fill_observation_parallel = serial_and_parallel(_fill_observation)
_received_serial, _received_parallel = serial_and_parallel(_received)


def fill_observation(out, positions, alive, c, grad_c, level, level_grad, link_idx, link_mask,
                     prox_idx, prox_mask, curve_nearest, curve_tangent, offsets) -> None:
    """Fill ``out`` ``(E, N, D)`` float32 in place by :func:`_fill_observation`."""
    e, n, _ = positions.shape
    pick(_fill_observation_serial, _fill_observation_parallel, e, n)(
        out, positions, alive, c, grad_c, level, level_grad,
        np.ascontiguousarray(link_idx), np.ascontiguousarray(link_mask),
        np.ascontiguousarray(prox_idx), np.ascontiguousarray(prox_mask),
        curve_nearest, curve_tangent, offsets,
    )


def received(obs, alive, rel, c, age, offsets) -> None:
    """Write the message buffers ``rel, c, age`` into the link blocks of ``obs`` in place, by
    :func:`_received_env`."""
    e, n, _ = obs.shape
    pick(_received_serial, _received_parallel, e, n)(obs, alive, rel, c, age, offsets)
