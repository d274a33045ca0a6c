"""An ellipse target, and the scenario that uses it: a new target shape in one file.

This module is the walk-through of ``docs/guides/adding.md``: a target kind is a frozen
dataclass subclassing :class:`~swarm_env.targets.TargetPart` with a new ``kind`` (defining the
class registers it, so ``target="ellipse"`` works in any scenario), and a scenario is a function
registered with :func:`~swarm_env.scenarios.register_scenario`. Nothing else in the package
changes: the world asks the target for ``C0`` and the distance, the observation gets its blocks
from the parts, the renderer asks each part to draw itself.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from swarm_env.fields import BumpField
from swarm_env.kernels.build import kernel
from swarm_env.parts import TargetPart, param
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario
from swarm_env.targets import TargetSample


@dataclasses.dataclass(frozen=True)
class EllipseTarget(TargetPart):
    """The ellipse ``p(s) = c + (a cos s, b sin s)``, ``a = semi_major``, ``b = semi_minor``, its
    centre ``c`` moving with the field's frame.

    As for the paper's circle, ``C0(x) = C(p(s*(x)))`` at the nearest point of the boundary;
    ``grad C0 = (grad C(p) . p') grad s*`` with ``grad s* = p' / (|p'|^2 + (p - x) . p'')``. The
    tangent is ``-p' / |p'|`` (clockwise, as the paper's law travels its circle). Relative error
    is the distance over the mean semi-axis ``(a + b) / 2``.

    The nearest point is found by bisection (Eberly's method): with ``x`` folded into the first
    quadrant, it is ``(a^2 x / (t + a^2), b^2 y / (t + b^2))`` at the one root ``t > -b^2`` of
    ``(a x / (t + a^2))^2 + (b y / (t + b^2))^2 = 1``, bracketed by ``[b y - b^2, |(a x, b y)| -
    b^2]``, halved ``bisection_steps`` times, then closed by Newton steps from its left end, which
    climb to the root without passing it (the function is convex and falling). Version 0 took
    Newton steps on ``(p - x) . p' = 0`` from the scaled angle, which end on a farther point of the
    ellipse from some starts inside it.
    """

    kind: ClassVar[str] = "ellipse"
    dims: ClassVar[tuple[int, ...]] = (2,)

    semi_major: float = param(2.2, "positive")
    semi_minor: float = param(1.5, "positive")
    bisection_steps: int = param(12, "int>=0")

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)  # the dimension (``dims``)
        if self.semi_minor > self.semi_major:
            raise ValueError(
                f"semi_minor ({self.semi_minor!r}) must be at most semi_major ({self.semi_major!r}): "
                "swap them to turn the ellipse"
            )

    def _curve(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a, b, cos, sin = self.semi_major, self.semi_minor, np.cos(s), np.sin(s)
        return (np.stack([a * cos, b * sin], -1), np.stack([-a * sin, b * cos], -1), np.stack([-a * cos, -b * sin], -1))

    def _nearest_parameter(self, local: np.ndarray) -> np.ndarray:
        """The parameter ``s`` of the nearest point of the ellipse to each point of ``local``
        (centred coordinates, ``(..., 2)``), by the bisection of the class docstring."""
        flat = np.ascontiguousarray(local, dtype=np.float64).reshape(-1, 2)
        s = _nearest_parameter(flat, self.semi_major, self.semi_minor, self.bisection_steps)
        return s.reshape(local.shape[:-1])

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        local = points - field.frame_offset(t)[:, None, :]
        s = self._nearest_parameter(local)
        p, d1, d2 = self._curve(s)
        nearest = p + field.frame_offset(t)[:, None, :]
        level, grad_at = field.evaluate(nearest, t)
        fp = np.maximum(np.sum(d1 * d1, -1) + np.sum((p - local) * d2, -1), 1e-12)
        level_grad = np.sum(grad_at * d1, -1, keepdims=True) * d1 / fp[..., None]
        tangent = -d1 / np.linalg.norm(d1, axis=-1, keepdims=True)
        distance = np.linalg.norm(local - p, axis=-1)
        return TargetSample(level, level_grad, nearest, distance, tangent, parameter=s)

    def scale(self, t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, 0.5 * (self.semi_major + self.semi_minor))

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        return np.mod(-sample.parameter / (2 * np.pi), 1.0)  # increasing along the tangent

    def extent(self, t: float) -> float:
        return max(self.semi_major, self.semi_minor)

    def draw(self, ax: Any, world: Any, e: int, extent: float = 2.0) -> None:
        p, _, _ = self._curve(np.linspace(0, 2 * np.pi, 200))
        p = p + world.env_field(e).frame_offset(world.t[e : e + 1])
        ax.plot(p[:, 0], p[:, 1], "r--", lw=1.2, label="target")


@kernel
def _nearest_parameter(points, a, b, steps):  # pragma: no cover - compiled
    """``s`` of the nearest point ``(a cos s, b sin s)`` to each row of ``points`` ``(M, 2)``."""
    out = np.empty(points.shape[0])
    for i in range(points.shape[0]):
        x, y = abs(points[i, 0]), abs(points[i, 1])
        if y == 0.0:  # on the major axis: inside the evolute's cusp (a x < a^2 - b^2) the nearest point leaves it
            if a * x < a * a - b * b:
                u = a * a * x / (a * a - b * b)
                v = b * np.sqrt(max(0.0, 1.0 - (u / a) ** 2))
            else:
                u, v = a, 0.0
        else:
            lo, hi = b * y - b * b, np.sqrt((a * x) ** 2 + (b * y) ** 2) - b * b
            for _ in range(steps):
                mid = 0.5 * (lo + hi)
                if (a * x / (mid + a * a)) ** 2 + (b * y / (mid + b * b)) ** 2 > 1.0:
                    lo = mid
                else:
                    hi = mid
            root = lo  # then Newton: F is convex and falling, so from the left it climbs to the root
            for _ in range(20):
                ra, rb = a * x / (root + a * a), b * y / (root + b * b)
                f = ra * ra + rb * rb - 1.0
                if f <= 0.0:
                    break
                step = f / (2.0 * (ra * ra / (root + a * a) + rb * rb / (root + b * b)))
                root += step
                if step <= 1e-16 * (abs(root) + b * b):
                    break
            u, v = a * a * x / (root + a * a), b * b * y / (root + b * b)
        out[i] = np.arctan2(np.copysign(v, points[i, 1]) / b, np.copysign(u, points[i, 0]) / a)
    return out


@register_scenario
def ellipse_2d() -> Scenario:
    """Not in the paper: the 25-agent swarm of Sec. IV on an ellipse of semi-axes 2.2 and 1.5
    (the walk-through of ``docs/guides/adding.md``)."""
    return Scenario(name="ellipse_2d", target=EllipseTarget())
