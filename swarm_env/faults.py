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
:mod:`swarm_env.topology`). Every draw comes from the world's seeded generator, here, in the
same order on both schedules of a step (failures, then noise, then the messages); the compiled
stages of :mod:`swarm_env.kernels.faults` apply them.
"""

from __future__ import annotations

import numpy as np

from swarm_env.kernels import all_finite, messages


def noise_draws(
    rng: np.random.Generator, shape: tuple[int, int, int], std_c: float, std_grad: float
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The sensor noise of one step: ``(E, N)`` for ``C`` and ``(E, N, dim)`` for ``grad C``
    (``shape``), each None when its std is 0; :func:`swarm_env.kernels.sensor_noise` adds them."""
    noise_c = rng.normal(0.0, std_c, shape[:2]) if std_c > 0 else None
    noise_g = rng.normal(0.0, std_grad, shape) if std_grad > 0 else None
    return noise_c, noise_g


def failure_draws(
    rng: np.random.Generator,
    shape: tuple[int, int],
    t_before: np.ndarray,
    dt: float,
    schedule: tuple[tuple[float, int], ...],
    rate: float,
) -> np.ndarray | None:
    """Agents ``(E, N)`` that fail in the step from ``t_before`` to ``t_before + dt`` if they are
    alive and inside the domain (:func:`swarm_env.kernels.terminate` applies that); None without
    failures. Every agent draws, living or not, so the draws do not depend on who is alive."""
    if not schedule and rate <= 0:
        return None
    t_after = t_before + dt
    failed = np.zeros(shape, dtype=bool)
    for time, agent in schedule:
        failed[:, agent] |= (t_before < time - 1e-12) & (t_after >= time - 1e-12)
    if rate > 0:
        failed |= rng.random(shape) < -np.expm1(-rate * dt)
    return failed


def step_draws(
    rng: np.random.Generator, config, t: np.ndarray, shape: tuple[int, int, int]
) -> tuple[np.ndarray | None, tuple[np.ndarray | None, np.ndarray | None]]:
    """The draws of one step of a world in state ``(E, N, dim)`` = ``shape`` at times ``t``,
    in their order: :func:`failure_draws`, then :func:`noise_draws` (the message draws come
    later, in :meth:`MessageBuffer.update`). Returns ``(fail, (noise_c, noise_g))``."""
    fail = None
    if config.failure_schedule or config.failure_rate > 0:
        fail = failure_draws(rng, shape[:2], t, config.dt, config.failure_schedule, config.failure_rate)
    if config.noise_c > 0 or config.noise_grad > 0:
        return fail, noise_draws(rng, shape, config.noise_c, config.noise_grad)
    return fail, (None, None)


def actuator_lag(velocity: np.ndarray, command: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """First-order lag of the actual velocity towards the command (``tau = 0``: none)."""
    if tau <= 0:
        return command
    return velocity + min(1.0, dt / tau) * (command - velocity)


def lagged_velocity(
    velocity: np.ndarray, command: np.ndarray, alive: np.ndarray, v_max: float, dt: float, tau: float
) -> tuple[np.ndarray, np.ndarray]:
    """One step of the actuator lag for ``(E, N, dim)`` velocities: the ``command`` is clipped to
    ``|v| <= v_max``, then the actual ``velocity`` follows it by :func:`actuator_lag` (zero for
    agents not ``alive``). Returns the new velocity and which living agents' commands were
    clipped. (The Euler stage clips again, a no-op on these.)"""
    with np.errstate(over="ignore"):
        speed = np.linalg.norm(command, axis=-1, keepdims=True)
    ratio = v_max / np.maximum(speed, 1e-300)
    if not all_finite(speed):  # |v| overflows (or a dead agent's is NaN): scale by max |v_d| first
        big = np.abs(command).max(axis=-1, keepdims=True)
        with np.errstate(invalid="ignore", divide="ignore"):
            scaled = (v_max / big) / np.linalg.norm(command / big, axis=-1, keepdims=True)
        ratio = np.where(np.isinf(speed), scaled, ratio)
    lagged = actuator_lag(velocity, command * np.minimum(1.0, ratio), dt, tau)
    return np.where(alive[..., None], lagged, 0.0), (speed[..., 0] > v_max) & alive


class MessageBuffer:
    """The last link message each agent received, and its age in steps.

    A message from link ``l`` of agent ``i`` carries the linked agent's position relative to
    ``i`` and its sensed ``C``. Each step each message arrives with probability
    ``1 - loss``; a link that changed (re-linking after a failure) is refreshed at once. On links
    re-formed every step, :meth:`follow_sources` first moves each message to the slot its source
    holds now.
    """

    def __init__(self, shape: tuple[int, int, int], dim: int, loss: float) -> None:
        self.loss = loss
        self.rel = np.zeros(shape + (dim,))
        self.c = np.zeros(shape)
        self.age = np.zeros(shape)
        self.source = np.full(shape, -1, dtype=np.int64)

    def follow_sources(self, link_idx: np.ndarray, link_mask: np.ndarray) -> None:
        """Before :meth:`update` on links that are re-formed every step (a dynamic topology):
        where a slot's new source ``link_idx`` (valid where ``link_mask``) held another slot of the
        same agent last step, that slot's message, age and source move here, so that only a new
        source is refreshed at once, not one that changed slot."""
        new = np.where(link_mask, link_idx, -1)
        match = (new[..., :, None] == self.source[..., None, :]) & (new[..., :, None] >= 0)  # (E, N, L, L)
        found = match.any(axis=-1)
        if not found.any():
            return
        old = np.argmax(match, axis=-1)  # the old slot of each new source (sources differ within an agent)
        for name in ("c", "age", "source"):
            buf = getattr(self, name)
            buf[...] = np.where(found, np.take_along_axis(buf, old, axis=-1), buf)
        self.rel[...] = np.where(found[..., None], np.take_along_axis(self.rel, old[..., None], axis=-2), self.rel)

    def update(
        self,
        rng: np.random.Generator,
        positions: np.ndarray,
        link_idx: np.ndarray,
        link_mask: np.ndarray,
        sensed_c: np.ndarray,
        fresh_envs: np.ndarray,
    ) -> None:
        """Receive this step's messages over the links ``link_idx`` ``(E, N, L)`` (valid where
        ``link_mask``): each carries the linked agent's position relative to the receiver and its
        ``sensed_c``; ``fresh_envs`` (bool ``(E,)``) receive everything. One uniform draw per link
        from ``rng``, then a compiled pass (:func:`swarm_env.kernels.messages`)."""
        draws = rng.random(self.c.shape)
        messages(positions, link_idx, link_mask, sensed_c, draws, self.loss, fresh_envs,
                 self.rel, self.c, self.age, self.source)
