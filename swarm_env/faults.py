"""Faults: noisy sensors, failing agents, lost messages and actuator lag. All off by default.

| option (``WorldConfig``) | default | effect |
| --- | --- | --- |
| ``noise_c`` | 0 | std of Gaussian noise added to the sensed ``C`` (the agent's own and what it reports to its links) |
| ``noise_grad`` | 0 | std of Gaussian noise added to each component of the sensed ``grad C`` |
| ``failure_schedule`` | ``()`` | ``((time, agent), ...)``: that agent fails at the first step reaching ``time`` |
| ``failure_rate`` | 0 | each living agent fails with probability ``1 - exp(-rate * dt)`` per step |
| ``message_loss`` | 0 | each link message (a linked agent's relative position and ``C``) is lost with this probability per step; the observation keeps the last received value and adds ``link_age``, its age in steps |
| ``actuation_lag`` | 0 | time constant ``tau`` of a first-order lag: ``v <- v + min(1, dt / tau) (v_cmd - v)`` |

The speed limit is ``v_max`` (always on). Noise and loss touch only what agents observe; rewards,
``infos`` and metrics use the true state. A failed agent is terminated and leaves ``agents``
that step, like one that leaves the domain, and ring and grid links close around it (see
:mod:`swarm_env.topology`). Every draw comes from the world's seeded generator.
"""

from __future__ import annotations

import numpy as np


def sensor_noise(
    rng: np.random.Generator, c: np.ndarray, grad_c: np.ndarray, std_c: float, std_grad: float
) -> tuple[np.ndarray, np.ndarray]:
    """``C`` and ``grad C`` as the agents sense them (copies; unchanged when both stds are 0)."""
    if std_c > 0:
        c = c + rng.normal(0.0, std_c, c.shape)
    if std_grad > 0:
        grad_c = grad_c + rng.normal(0.0, std_grad, grad_c.shape)
    return c, grad_c


def failures(
    rng: np.random.Generator,
    alive: np.ndarray,
    t_before: np.ndarray,
    t_after: np.ndarray,
    schedule: tuple[tuple[float, int], ...],
    rate: float,
    dt: float,
) -> np.ndarray:
    """Agents ``(E, N)`` that fail in the step from ``t_before`` to ``t_after``."""
    failed = np.zeros(alive.shape, dtype=bool)
    for time, agent in schedule:
        failed[:, agent] |= (t_before < time - 1e-12) & (t_after >= time - 1e-12)
    if rate > 0:
        failed |= rng.random(alive.shape) < -np.expm1(-rate * dt)
    return failed & alive


def actuator_lag(velocity: np.ndarray, command: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """First-order lag of the actual velocity towards the command (``tau = 0``: none)."""
    if tau <= 0:
        return command
    return velocity + min(1.0, dt / tau) * (command - velocity)


class MessageBuffer:
    """The last link message each agent received, and its age in steps.

    A message from link ``l`` of agent ``i`` carries the linked agent's position relative to
    ``i`` and its sensed ``C``. Each step each message arrives with probability
    ``1 - loss``; a link that changed (re-linking after a failure) is refreshed at once.
    """

    def __init__(self, shape: tuple[int, int, int], dim: int, loss: float) -> None:
        self.loss = loss
        self.rel = np.zeros(shape + (dim,))
        self.c = np.zeros(shape)
        self.age = np.zeros(shape)
        self.source = np.full(shape, -1, dtype=np.int64)

    def update(
        self,
        rng: np.random.Generator,
        rel: np.ndarray,
        c: np.ndarray,
        source: np.ndarray,
        fresh_envs: np.ndarray | None = None,
    ) -> None:
        """Receive this step's messages ``rel`` ``(E, N, L, dim)`` and ``c`` ``(E, N, L)`` from
        the agents ``source`` ``(E, N, L)``; ``fresh_envs`` (bool ``(E,)``) receive everything."""
        arrived = rng.random(c.shape) >= self.loss
        arrived |= source != self.source
        if fresh_envs is not None:
            arrived |= fresh_envs[:, None, None]
        self.rel = np.where(arrived[..., None], rel, self.rel)
        self.c = np.where(arrived, c, self.c)
        self.age = np.where(arrived, 0.0, self.age + 1.0)
        self.source = source.copy()
