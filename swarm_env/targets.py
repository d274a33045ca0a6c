"""Targets: what "the boundary" is.

A target gives, at any point ``x`` and time ``t``, the target level ``C0(x, t)`` and its gradient
(the goal potential ``P = (C - C0)^2`` of eq. (1) needs both), the nearest point of the boundary,
the true distance to it, and a unit tangent for "progress along the boundary".

| target | boundary | ``C0(x)`` | relative error |
| --- | --- | --- | --- |
| :class:`CircleTarget` (2D) | circle of radius ``R(t) = R0 + v0 t`` | ``C`` at the radial projection of ``x`` on the circle (Section II) | ``abs(abs(x - c) - R) / R`` |
| :class:`CircleTarget` (3D) | sphere | ``C`` at the radial projection on the sphere (Section V) | same |
| :class:`CurveTarget` (3D) | the curve of eq. (exquisite) on the unit sphere | ``C`` at the nearest point of the curve | distance to the curve / sphere radius |
| :class:`LevelSetTarget` | ``C = c0`` of the field | the constant ``c0`` | distance to the level set / ``scale`` |

Prescribed targets (circle, sphere, curve) move with the field's frame: when the field translates
(Section IV, eq. (initsp)) their centre translates with it. Relative error follows
PAPER_NOTES.md item 8: the paper does not define it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_env.fields import BumpField, StaticField
from swarm_env.geometry import perp
from swarm_env.kernels import circle_target

_EPS = 1e-12


@dataclass
class TargetSample:
    """What a target says about a batch of points (all arrays batched ``(E, K, ...)``).

    Attributes:
        level: ``C0`` at the points, ``(E, K)``.
        level_grad: ``grad C0``, ``(E, K, dim)``.
        nearest: the nearest boundary point, ``(E, K, dim)``.
        distance: true distance to the boundary, ``(E, K)``.
        tangent: unit tangent of the boundary at ``nearest`` (zero where a surface target has no
            preferred direction), ``(E, K, dim)``.
        parameter: the curve parameter ``phi`` of the nearest point (curve targets), else None.

    A coordinate along the boundary in ``[0, 1)``, for coverage, comes from
    ``target.coordinate(field, sample, t)``: it is not needed in a step, so it is not computed there.
    """

    level: np.ndarray
    level_grad: np.ndarray
    nearest: np.ndarray
    distance: np.ndarray
    tangent: np.ndarray
    parameter: np.ndarray | None = None


def _unit(v: np.ndarray, fallback_axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors and norms; a zero vector maps to the unit vector of ``fallback_axis``."""
    norm = np.linalg.norm(v, axis=-1)
    safe = norm > _EPS
    unit = np.where(safe[..., None], v / np.where(safe, norm, 1.0)[..., None], 0.0)
    unit[..., fallback_axis] = np.where(safe, unit[..., fallback_axis], 1.0)
    return unit, norm


@dataclass(frozen=True)
class CircleTarget:
    """The paper's prescribed circle (2D) or sphere (3D), optionally expanding.

    ``C0(x) = C(c + R u)`` with ``u = (x - c) / |x - c|`` (Section II: "C0 is the concentration on
    the boundary ... taking x and y on the circle of radius 2"). Its gradient follows from the
    chain rule, ``grad C0 = (R / r) (I - u u^T) grad C(c + R u)``. The radius grows as
    ``R(t) = radius + expansion_speed * t`` (Section II's expanding boundary, ``v0 = 2``).

    In 2D the tangent is ``perp(-u)``, the direction the paper's law ``perp(grad C)`` travels on a
    field that falls outwards (clockwise here). In 3D a sphere has no preferred tangent: zero.
    """

    radius: float = 2.0
    centre: tuple[float, ...] = (0.0, 0.0)
    expansion_speed: float = 0.0

    def __post_init__(self) -> None:
        if self.radius <= 0:
            raise ValueError(f"CircleTarget radius must be positive, got {self.radius}")
        object.__setattr__(self, "_centre", np.asarray(self.centre, dtype=float))
        object.__setattr__(self, "_static_centres", {})

    @property
    def dim(self) -> int:
        return len(self.centre)

    def radius_at(self, t: np.ndarray) -> np.ndarray:
        """Radius ``R0 + v0 t`` at times ``t`` ``(E,)`` (read-only when the circle does not grow)."""
        if self.expansion_speed == 0:
            cache = self._static_centres
            key = ("radius", t.shape[0])
            if key not in cache:
                cache[key] = np.full(t.shape[0], float(self.radius))
                cache[key].flags.writeable = False
            return cache[key]
        return self.radius + self.expansion_speed * t

    def scale(self, t: np.ndarray) -> np.ndarray:
        """The boundary's size for relative error: its radius, ``(E,)``."""
        return self.radius_at(t)

    def centre_at(self, field: BumpField, t: np.ndarray) -> np.ndarray:
        """Centre ``(E, dim)`` at times ``t``: it moves with the field's frame."""
        if isinstance(field.motion, StaticField):
            cache = self._static_centres  # one contiguous (E, dim) array per batch size (and radii)
            if t.shape[0] not in cache:
                cache[t.shape[0]] = np.tile(self._centre, (t.shape[0], 1))
            return cache[t.shape[0]]
        return self._centre + field.frame_offset(t)

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        c = self.centre_at(field, t)
        radius = self.radius_at(t)
        # the projection, C0 and grad C0 are one compiled pass (swarm_env.kernels.circle_target)
        level, level_grad, nearest, distance, tangent = circle_target(
            points, c, radius, field.centres_at(t), field.sigma, field.weights, field.offset
        )
        return TargetSample(level=level, level_grad=level_grad, nearest=nearest, distance=distance, tangent=tangent)

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        """Place along the boundary in ``[0, 1)``: in 2D the angle, increasing along the tangent;
        in 3D the azimuth."""
        rel = sample.nearest - self.centre_at(field, t)[:, None, :]
        angle = np.arctan2(rel[..., 1], rel[..., 0]) / (2 * np.pi)
        return np.mod(-angle if self.dim == 2 else angle, 1.0)


def viviani_curve(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (exquisite): ``(cos^2 phi, cos phi sin phi, sin phi)`` and its first two derivatives."""
    c, s = np.cos(phi), np.sin(phi)
    point = np.stack([c * c, c * s, s], axis=-1)
    d1 = np.stack([-2 * c * s, c * c - s * s, c], axis=-1)
    d2 = np.stack([-2 * (c * c - s * s), -4 * c * s, -s], axis=-1)
    return point, d1, d2


@dataclass(frozen=True)
class CurveTarget:
    """The paper's curve on the sphere (eq. (exquisite)), scaled by ``radius`` about ``centre``.

    ``C0(x) = C(p(x))`` where ``p(x) = centre + radius * curve(phi*(x))`` is the nearest point of
    the curve (Section V: "evaluating C0 at x, y and z given by (exquisite)"). ``phi*`` is found
    on a table of ``samples`` points and refined by Newton steps on ``(p - x) . p' = 0``; its
    gradient ``grad phi* = p' / (|p'|^2 + (p - x) . p'')`` gives
    ``grad C0 = (grad C(p) . p') grad phi*``.
    """

    radius: float = 1.0
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)
    samples: int = 512
    newton_steps: int = 3

    @property
    def dim(self) -> int:
        return 3

    def scale(self, t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, self.radius)

    def _table(self) -> tuple[np.ndarray, np.ndarray]:
        phi = np.linspace(0.0, 2 * np.pi, self.samples, endpoint=False)
        return phi, self.radius * viviani_curve(phi)[0]

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        c = np.asarray(self.centre, dtype=float) + field.frame_offset(t)
        local = points - c[:, None, :]
        phi_table, curve_table = self._table()
        # coarse nearest sample: |x|^2 - 2 x.p + |p|^2, as a matrix product
        score = -2.0 * local @ curve_table.T + np.sum(curve_table**2, axis=-1)
        phi = phi_table[np.argmin(score, axis=-1)]
        for _ in range(self.newton_steps):
            p, d1, d2 = (self.radius * a for a in viviani_curve(phi))
            f = np.sum((p - local) * d1, axis=-1)
            fp = np.sum(d1 * d1, axis=-1) + np.sum((p - local) * d2, axis=-1)
            phi = phi - np.where(fp > _EPS, f / np.maximum(fp, _EPS), 0.0)
        p, d1, d2 = (self.radius * a for a in viviani_curve(phi))
        nearest = p + c[:, None, :]
        level, grad_at = field.evaluate(nearest, t)
        fp = np.sum(d1 * d1, axis=-1) + np.sum((p - local) * d2, axis=-1)
        grad_phi = np.where((fp > _EPS)[..., None], d1 / np.maximum(fp, _EPS)[..., None], 0.0)
        level_grad = np.sum(grad_at * d1, axis=-1, keepdims=True) * grad_phi
        tangent, _ = _unit(d1)
        return TargetSample(
            level=level,
            level_grad=level_grad,
            nearest=nearest,
            distance=np.linalg.norm(local - p, axis=-1),
            tangent=tangent,
            parameter=phi,
        )

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        """``phi / 2 pi`` of the nearest curve point, in ``[0, 1)``."""
        return np.mod(sample.parameter / (2 * np.pi), 1.0)


@dataclass(frozen=True)
class LevelSetTarget:
    """A plain level set ``C = c0`` of any field (the random-field training task).

    ``C0 = c0`` everywhere, so ``grad C0 = 0``. The nearest point is found by ``newton_steps``
    steps of ``x <- x - (C - c0) grad C / |grad C|^2`` (each step at most ``max_step`` long), and
    the distance is the length of that path's chord. Relative error divides it by ``scale``
    (default 2, the radius of the paper's circle, so figures compare with the paper scenarios).
    The tangent is ``perp(grad C) / |grad C|`` in 2D (the paper's direction of travel), zero in 3D.
    """

    c0: float = 0.0
    scale_length: float = 2.0
    newton_steps: int = 3
    max_step: float = 0.5
    dim: int = 2

    def scale(self, t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, self.scale_length)

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        x = points
        for _ in range(self.newton_steps):
            c, g = field.evaluate(x, t)
            g2 = np.sum(g * g, axis=-1)
            step = np.where((g2 > _EPS)[..., None], ((c - self.c0) / np.maximum(g2, _EPS))[..., None] * g, 0.0)
            length = np.linalg.norm(step, axis=-1, keepdims=True)
            step = step * np.minimum(1.0, self.max_step / np.maximum(length, _EPS))
            x = x - step
        _, g = field.evaluate(x, t)
        tangent = _unit(perp(g))[0] if self.dim == 2 else np.zeros_like(x)
        return TargetSample(
            level=np.full(points.shape[:-1], self.c0),
            level_grad=np.zeros_like(points),
            nearest=x,
            distance=np.linalg.norm(points - x, axis=-1),
            tangent=tangent,
        )

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        """In 2D the angle of the nearest point about the mean bump centre, increasing along the
        tangent; in 3D zero (coverage is not defined for 3D level sets)."""
        if self.dim != 2:
            return np.zeros(sample.distance.shape)
        rel = sample.nearest - field.centres_at(t).mean(axis=1)[:, None, :]
        return np.mod(-np.arctan2(rel[..., 1], rel[..., 0]) / (2 * np.pi), 1.0)


Target = CircleTarget | CurveTarget | LevelSetTarget
