"""Concentration fields: the paper's ``C = tanh(F - 3/4)`` with ``F`` a sum of Gaussian bumps.

Everything is batched: centres are shaped ``(envs, bumps, dim)`` and points ``(envs, points, dim)``,
so one evaluation serves one environment or thousands.

| paper | here |
| --- | --- |
| eq. (confunction), 2D: ``C = tanh(F - 3/4)``, ``F = sum_i exp(-|x - x_i|^2 / sigma^2)`` | :func:`concentration` |
| eq. (concfunction), 3D: the same in three dimensions | :func:`concentration` |
| 2D time dependence: ``(A0 cos(2 pi t/40), A0 sin(2 pi t/30))`` | :class:`PeriodicTranslation` |
| 3D time dependence, eq. (initsp): ``A0 cos(2 pi t / T)`` with ``T = 40, 30, 20`` | :class:`PeriodicTranslation` |
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from swarm_env.kernels import bump_field

#: The four bump centres of eq. (confunction).
PAPER_CENTRES_2D = np.array([[1.0, 0.0], [0.0, -0.5], [-1.5, 0.5], [0.15, 1.0]])
#: The four bump centres of eq. (concfunction).
PAPER_CENTRES_3D = np.array(
    [[1.0, 0.0, -1.0], [0.0, -0.5, 0.5], [-1.5, 0.5, 0.0], [0.15, 1.0, -0.5]]
)
#: The constant 3/4 subtracted inside the tanh.
PAPER_OFFSET = 0.75
#: The bump width sigma.
PAPER_SIGMA = 1.0


def concentration(
    points: np.ndarray,
    centres: np.ndarray,
    sigma: np.ndarray,
    weights: np.ndarray,
    offset: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (confunction) and (concfunction): ``C = tanh(F - offset)`` and its analytic gradient.

    ``F(x) = sum_m w_m exp(-|x - x_m|^2 / sigma_m^2)``; the paper has ``w_m = 1``, ``sigma_m = 1``,
    ``offset = 3/4``.

    Args:
        points: ``(E, K, dim)`` evaluation points.
        centres: ``(E, M, dim)`` bump centres (already moved to time ``t``).
        sigma: ``(E, M)`` bump widths.
        weights: ``(E, M)`` bump heights.
        offset: the constant subtracted from ``F``.

    Returns:
        ``C`` shaped ``(E, K)`` and ``grad C`` shaped ``(E, K, dim)``.
    """
    # the loop over points and bumps is compiled: see swarm_env.kernels
    return bump_field(points, centres, sigma, weights, offset)


class FieldMotion(Protocol):
    """How the bumps move in time: the general hook for a time-dependent field.

    ``centre_offsets(t)`` gives the displacement of every bump centre, ``(E, M, dim)`` for times
    ``t`` shaped ``(E,)``. ``frame_offset(t)`` gives the displacement ``(E, dim)`` that a
    prescribed target (circle, sphere, curve) follows: for a rigid translation of the whole field
    it is that translation.
    """

    def centre_offsets(self, t: np.ndarray, n_bumps: int, dim: int) -> np.ndarray: ...

    def frame_offset(self, t: np.ndarray, dim: int) -> np.ndarray: ...


@dataclass(frozen=True)
class StaticField:
    """No motion: the field of Sections II-IV."""

    def centre_offsets(self, t: np.ndarray, n_bumps: int, dim: int) -> np.ndarray:
        return np.zeros((t.shape[0], n_bumps, dim))

    def frame_offset(self, t: np.ndarray, dim: int) -> np.ndarray:
        return np.zeros((t.shape[0], dim))


@dataclass(frozen=True)
class PeriodicTranslation:
    """The paper's periodic translation of the whole field, axis ``k`` moving as
    ``amplitude * cos(2 pi t / periods[k] - phases[k])``.

    The 2D defaults ``periods=(40, 30)``, ``phases=(0, pi/2)`` give ``(A0 cos(2 pi t/40),
    A0 sin(2 pi t/30))`` of Section IV; the 3D law of eq. (initsp) is ``periods=(40, 30, 20)``,
    ``phases=(0, 0, 0)`` (see :func:`paper_translation`).
    """

    amplitude: float
    periods: tuple[float, ...]
    phases: tuple[float, ...]

    def frame_offset(self, t: np.ndarray, dim: int) -> np.ndarray:
        if len(self.periods) != dim or len(self.phases) != dim:
            raise ValueError(
                f"PeriodicTranslation has {len(self.periods)} periods and {len(self.phases)} "
                f"phases, expected {dim} of each for a {dim}D field"
            )
        periods = np.asarray(self.periods, dtype=float)
        phases = np.asarray(self.phases, dtype=float)
        return self.amplitude * np.cos(2.0 * np.pi * t[:, None] / periods - phases)

    def centre_offsets(self, t: np.ndarray, n_bumps: int, dim: int) -> np.ndarray:
        return np.repeat(self.frame_offset(t, dim)[:, None, :], n_bumps, axis=1)


def paper_translation(amplitude: float, dim: int) -> PeriodicTranslation:
    """The translation the paper uses in ``dim`` dimensions (Section IV for 2D, eq. (initsp) for 3D)."""
    if dim == 2:
        return PeriodicTranslation(amplitude, (40.0, 30.0), (0.0, np.pi / 2))
    if dim == 3:
        return PeriodicTranslation(amplitude, (40.0, 30.0, 20.0), (0.0, 0.0, 0.0))
    raise ValueError(f"the paper's translation exists in 2 or 3 dimensions, got dim={dim}")


@dataclass
class BumpField:
    """A batched sum-of-Gaussians concentration field, possibly moving.

    Attributes:
        centres: ``(E, M, dim)`` bump centres at ``t = 0``.
        sigma: ``(E, M)`` widths.
        weights: ``(E, M)`` heights.
        offset: the constant inside the tanh (3/4 in the paper).
        motion: a :class:`FieldMotion`; :class:`StaticField` by default.
    """

    centres: np.ndarray
    sigma: np.ndarray
    weights: np.ndarray
    offset: float = PAPER_OFFSET
    motion: FieldMotion = field(default_factory=StaticField)

    @property
    def dim(self) -> int:
        return int(self.centres.shape[-1])

    def centres_at(self, t: np.ndarray) -> np.ndarray:
        """Bump centres at times ``t`` shaped ``(E,)``."""
        if isinstance(self.motion, StaticField):
            return self.centres
        n_bumps = self.centres.shape[1]
        return self.centres + self.motion.centre_offsets(t, n_bumps, self.dim)

    def frame_offset(self, t: np.ndarray) -> np.ndarray:
        """Displacement ``(E, dim)`` of the frame a prescribed target moves with."""
        return self.motion.frame_offset(t, self.dim)

    def env(self, e: int) -> BumpField:
        """A one-env view of this batched field (env ``e``)."""
        return dataclasses.replace(
            self, centres=self.centres[e : e + 1], sigma=self.sigma[e : e + 1], weights=self.weights[e : e + 1]
        )

    def evaluate(self, points: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``C`` and ``grad C`` at ``points`` ``(E, K, dim)`` and times ``t`` ``(E,)``."""
        return concentration(points, self.centres_at(t), self.sigma, self.weights, self.offset)


def paper_field(dim: int, num_envs: int, motion: FieldMotion | None = None) -> BumpField:
    """The paper's four-bump field in 2D (eq. confunction) or 3D (eq. concfunction)."""
    if dim == 2:
        centres = PAPER_CENTRES_2D
    elif dim == 3:
        centres = PAPER_CENTRES_3D
    else:
        raise ValueError(f"the paper's field exists in 2 or 3 dimensions, got dim={dim}")
    n = centres.shape[0]
    return BumpField(
        centres=np.broadcast_to(centres, (num_envs, n, dim)).copy(),
        sigma=np.full((num_envs, n), PAPER_SIGMA),
        weights=np.ones((num_envs, n)),
        offset=PAPER_OFFSET,
        motion=motion if motion is not None else StaticField(),
    )


@dataclass(frozen=True)
class RandomBumpGenerator:
    """Random fields for training that must generalise: ``n_bumps`` Gaussian bumps with centres
    uniform in ``[-centre_extent, centre_extent]^dim``, widths uniform in ``sigma_range`` and unit
    heights, drawn from the environment's generator at every reset.
    """

    n_bumps: int = 4
    centre_extent: float = 1.2
    sigma_range: tuple[float, float] = (0.7, 1.2)

    def sample(self, rng: np.random.Generator, count: int, dim: int) -> tuple[np.ndarray, ...]:
        """Centres ``(count, M, dim)``, widths ``(count, M)`` and heights ``(count, M)``."""
        centres = rng.uniform(-self.centre_extent, self.centre_extent, (count, self.n_bumps, dim))
        sigma = rng.uniform(*self.sigma_range, (count, self.n_bumps))
        return centres, sigma, np.ones((count, self.n_bumps))
