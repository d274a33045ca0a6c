"""Lossy links."""
from __future__ import annotations

import numpy as np
from numba import njit, prange

from swarm_env.kernels.build import FLAGS, pick, serial_and_parallel


@njit(**FLAGS)
def _messages_env(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, e,
                  rel, c, age, source):  # pragma: no cover - compiled
    """Lossy links of env ``e`` (:class:`swarm_env.faults.MessageBuffer`): link ``l`` of agent
    ``i`` carries the linked agent's position relative to ``i`` and its sensed ``C`` (zero on a
    dead link, whose source is -1); it arrives if ``draws >= loss``, if its source changed
    (re-linking) or if the env is ``fresh``. An arrived message resets its age to 0, others age
    by one step."""
    n, n_links, dim = link_idx.shape[1], link_idx.shape[2], positions.shape[2]
    for i in range(n):
        for slot in range(n_links):
            j = link_idx[e, i, slot]
            m = 1.0 if link_mask[e, i, slot] else 0.0
            src = j if link_mask[e, i, slot] else -1
            if draws[e, i, slot] >= loss or src != source[e, i, slot] or fresh[e]:
                for d in range(dim):
                    rel[e, i, slot, d] = (positions[e, j, d] - positions[e, i, d]) * m
                c[e, i, slot] = sensed_c[e, j] * m
                age[e, i, slot] = 0.0
            else:
                age[e, i, slot] += 1.0
            source[e, i, slot] = src


def _messages(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, rel, c, age, source):  # pragma: no cover
    """:func:`_messages_env` for every env."""
    for e in prange(positions.shape[0]):
        _messages_env(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, e, rel, c, age, source)


_messages_serial, _messages_parallel = serial_and_parallel(_messages)


def messages(positions, link_idx, link_mask, sensed_c, draws, loss: float, fresh, rel, c, age, source) -> None:
    """Update the message buffers ``rel, c, age, source`` in place by :func:`_messages_env`."""
    e, n, _ = positions.shape
    pick(_messages_serial, _messages_parallel, e, n)(
        positions, np.ascontiguousarray(link_idx), np.ascontiguousarray(link_mask),
        np.ascontiguousarray(sensed_c, dtype=np.float64), draws, float(loss), np.ascontiguousarray(fresh),
        rel, c, age, source,
    )
