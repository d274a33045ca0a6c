"""Faults: who is removed this step, sensor noise, lossy links (:mod:`swarm_env.faults` draws).

| stage (per env) | batch kernel | computes |
| --- | --- | --- |
| :func:`_terminate_env` | :func:`terminate` | ``failed = fail & alive & ~outside``; agents outside or failed leave ``alive`` |
| :func:`_noise_env` | :func:`sensor_noise` | ``sensed C = C + noise_c``, ``sensed grad C = grad C + noise_g`` |
| :func:`_messages_env` | :func:`messages` | the lossy-link buffer of :class:`swarm_env.faults.MessageBuffer` |

The random draws come from the world's generator in Python (:mod:`swarm_env.faults`), in one
order for both schedules; these stages only apply them. An absent fault is a zero-size array.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from swarm_env.kernels.build import kernel, pick, serial_and_parallel


@kernel
def _terminate_env(alive, outside, fail, e, was_alive, failed):  # pragma: no cover - compiled
    """Who leaves env ``e`` this step: ``was_alive`` copies ``alive``; ``failed`` marks the living
    agents still inside the domain that ``fail`` (``(E, N)``, or size zero for no failures);
    ``outside`` becomes "left or failed", and those agents leave ``alive``. Returns how many left."""
    removed = 0
    for i in range(alive.shape[1]):
        was_alive[e, i] = alive[e, i]
        failed[e, i] = fail.size > 0 and fail[e, i] and alive[e, i] and not outside[e, i]
        outside[e, i] = outside[e, i] or failed[e, i]
        if outside[e, i]:
            alive[e, i] = False
            removed += 1
    return removed


@kernel
def _noise_env(c, grad_c, noise_c, noise_g, e, sensed_c, sensed_g):  # pragma: no cover - compiled
    """Sensor noise of env ``e``: ``sensed_c = c + noise_c`` and ``sensed_g = grad_c + noise_g``;
    a zero-size ``noise_*`` leaves its ``sensed_*`` unwritten (then pass ``c`` or ``grad_c``
    itself)."""
    if noise_c.size:
        for i in range(c.shape[1]):
            sensed_c[e, i] = c[e, i] + noise_c[e, i]
    if noise_g.size:
        for i in range(grad_c.shape[1]):
            for d in range(grad_c.shape[2]):
                sensed_g[e, i, d] = grad_c[e, i, d] + noise_g[e, i, d]


@kernel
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


@kernel
def _terminate(alive, outside, fail, was_alive, failed):  # pragma: no cover - compiled
    """:func:`_terminate_env` for every env (serial: one pass over the agents)."""
    removed = 0
    for e in range(alive.shape[0]):
        removed += _terminate_env(alive, outside, fail, e, was_alive, failed)
    return removed


@kernel
def _sensor_noise(c, grad_c, noise_c, noise_g, sensed_c, sensed_g):  # pragma: no cover - compiled
    """:func:`_noise_env` for every env (serial: one addition per value)."""
    for e in range(c.shape[0]):
        _noise_env(c, grad_c, noise_c, noise_g, e, sensed_c, sensed_g)


def _messages(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, rel, c, age, source):  # pragma: no cover
    """:func:`_messages_env` for every env."""
    for e in prange(positions.shape[0]):
        _messages_env(positions, link_idx, link_mask, sensed_c, draws, loss, fresh, e, rel, c, age, source)


_messages_serial, _messages_parallel = serial_and_parallel(_messages)


#: The zero-size stand-ins of absent faults.
NO_NOISE_C = np.zeros((0, 0))
NO_NOISE_G = np.zeros((0, 0, 0))
NO_FAILURES = np.zeros((0, 0), np.bool_)


def terminate(alive: np.ndarray, outside: np.ndarray, fail: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, int]:
    """Remove the agents that left (``outside``, updated in place to "left or failed") or
    ``fail`` (``(E, N)`` or None) from ``alive`` in place, by :func:`_terminate_env`. Returns
    ``(was_alive, failed, removed)``."""
    was_alive = np.empty(alive.shape, np.bool_)
    failed = np.empty(alive.shape, np.bool_)
    removed = _terminate(alive, outside, NO_FAILURES if fail is None else fail, was_alive, failed)
    return was_alive, failed, removed


def sensor_noise(c: np.ndarray, grad_c: np.ndarray, noise_c: np.ndarray | None,
                 noise_g: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """``C`` and ``grad C`` as the agents sense them, by :func:`_noise_env`: new arrays where a
    noise is given, ``c`` or ``grad_c`` itself where it is None."""
    sensed_c = c if noise_c is None else np.empty(c.shape)
    sensed_g = grad_c if noise_g is None else np.empty(grad_c.shape)
    _sensor_noise(c, grad_c, NO_NOISE_C if noise_c is None else noise_c, NO_NOISE_G if noise_g is None else noise_g,
                  sensed_c, sensed_g)
    return sensed_c, sensed_g


def messages(positions, link_idx, link_mask, sensed_c, draws, loss: float, fresh, rel, c, age, source) -> None:
    """Update the message buffers ``rel, c, age, source`` in place by :func:`_messages_env`."""
    e, n, _ = positions.shape
    pick(_messages_serial, _messages_parallel, e, n)(
        positions, np.ascontiguousarray(link_idx), np.ascontiguousarray(link_mask),
        np.ascontiguousarray(sensed_c, dtype=np.float64), draws, float(loss), np.ascontiguousarray(fresh),
        rel, c, age, source,
    )
