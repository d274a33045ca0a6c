"""Field parts: which concentration ``C`` the agents sense, and what a reset draws.

| kind | ``C`` |
| --- | --- |
| ``paper`` | the paper's four bumps, eqs. (confunction) / (concfunction) |
| ``random`` | ``n_bumps`` random bumps, drawn again at every reset |

Both may move: ``A0`` translates the field as in Section IV and eq. (initsp); ``field_motion``
takes any :class:`swarm_env.fields.FieldMotion`.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from swarm_env.checks import got
from swarm_env.fields import BumpField, FieldMotion, RandomBumpGenerator, paper_field, paper_translation
from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class FieldPart(Part):
    """The base of field kinds: ``C = tanh(F - offset)``. A kind builds the runtime field (an
    object with ``evaluate(points, t)``, ``dim``, ``centres_at(t)``, ``frame_offset(t)`` and
    ``env(e)``, as :class:`swarm_env.fields.BumpField`) and says what a reset draws."""

    family: ClassVar[str] = "field"
    selector: ClassVar[str | None] = "field_kind"

    offset: float = param(0.75, "finite")

    def build(self, scenario: Any, num_envs: int) -> Any:
        """The runtime field of ``num_envs`` envs."""
        raise NotImplementedError

    def resample(self, field: Any, rng: np.random.Generator, envs: np.ndarray) -> None:
        """Draw what a reset of ``envs`` draws, and restart their field (nothing for a fixed one)."""

    def peak(self, field: Any, envs: np.ndarray) -> np.ndarray:
        """Where the concentration of ``envs`` is highest at ``t = 0``, ``(len(envs), dim)``: what
        a start around the peak (``random_ring``) is centred on. A kind that has one lists
        ``"peak"`` in ``provides``."""
        raise NotImplementedError(f"field_kind {self.kind!r} has no peak (it does not provide 'peak')")


def tallest_bump(field: BumpField, envs: np.ndarray) -> np.ndarray:
    """The centre ``(len(envs), dim)`` of the bump whose centre has the highest ``F`` at ``t = 0``
    (the start of a random-field run)."""
    centres = field.centres_at(np.zeros(field.centres.shape[0]))[envs]
    diff = centres[:, :, None, :] - centres[:, None, :, :]
    sq = np.sum(diff * diff, axis=-1)
    s2 = field.sigma[envs] ** 2
    f = np.sum(field.weights[envs][:, None, :] * np.exp(-sq / s2[:, None, :]), axis=-1)
    return centres[np.arange(envs.size), np.argmax(f, axis=-1)]


@dataclasses.dataclass(frozen=True)
class BumpFieldPart(FieldPart):
    """Gaussian bumps (a :class:`~swarm_env.fields.BumpField`), widths scaled by ``sigma``,
    optionally moving: ``A0`` translates the field as the paper does, ``field_motion`` takes any
    :class:`~swarm_env.fields.FieldMotion`."""

    provides: ClassVar[frozenset[str]] = frozenset({"bumps", "peak"})

    sigma: float = param(1.0, "positive")
    A0: float = param(0.0, "finite")
    field_motion: FieldMotion | None = param(None)

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        motion = self.field_motion
        if motion is not None and not (
            callable(getattr(motion, "centre_offsets", None)) and callable(getattr(motion, "frame_offset", None))
        ):
            raise ValueError(
                "field_motion must be None or a swarm_env.fields.FieldMotion (with methods "
                f"centre_offsets(t, n_bumps, dim) and frame_offset(t, dim)), got {got(motion)}"
            )

    def peak(self, field: BumpField, envs: np.ndarray) -> np.ndarray:
        """The centre of the tallest bump (:func:`tallest_bump`)."""
        return tallest_bump(field, envs)

    def motion(self, dim: int) -> FieldMotion | None:
        if self.field_motion is None and self.A0 != 0.0:
            return paper_translation(self.A0, dim)
        return self.field_motion


@dataclasses.dataclass(frozen=True)
class PaperField(BumpFieldPart):
    """The paper's four unit bumps (eq. (confunction) in 2D, (concfunction) in 3D)."""

    kind: ClassVar[str] = "paper"

    def build(self, scenario: Any, num_envs: int) -> BumpField:
        dim = scenario.agents.dim
        field = paper_field(dim, num_envs, self.motion(dim))
        field.sigma = field.sigma * self.sigma
        field.offset = self.offset
        return field


@dataclasses.dataclass(frozen=True)
class RandomField(BumpFieldPart):
    """``n_bumps`` random Gaussian bumps (:class:`swarm_env.fields.RandomBumpGenerator`), drawn
    again at every reset (not in the paper; for training)."""

    kind: ClassVar[str] = "random"

    n_bumps: int = param(4, "int>=1")

    def build(self, scenario: Any, num_envs: int) -> BumpField:
        dim = scenario.agents.dim
        field = paper_field(dim, num_envs, self.motion(dim))
        m = self.n_bumps
        field.centres = np.zeros((num_envs, m, dim))
        field.sigma = np.ones((num_envs, m)) * self.sigma
        field.weights = np.ones((num_envs, m))
        field.offset = self.offset
        return field

    def resample(self, field: BumpField, rng: np.random.Generator, envs: np.ndarray) -> None:
        if envs.size == 0:
            return
        centres, sigma, weights = RandomBumpGenerator(n_bumps=self.n_bumps).sample(rng, envs.size, field.dim)
        field.centres[envs] = centres
        field.sigma[envs] = sigma * self.sigma
        field.weights[envs] = weights
