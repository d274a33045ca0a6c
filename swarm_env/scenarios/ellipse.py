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
from swarm_env.parts import TargetPart, param
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario
from swarm_env.targets import TargetSample


@dataclasses.dataclass(frozen=True)
class EllipseTarget(TargetPart):
    """The ellipse ``p(s) = c + (a cos s, b sin s)``, ``a = semi_major``, ``b = semi_minor``, its
    centre ``c`` moving with the field's frame.

    As for the paper's circle, ``C0(x) = C(p(s*(x)))`` at the nearest point of the boundary;
    ``s*`` comes from Newton steps on ``(p - x) . p' = 0`` started at the angle of ``x`` scaled to
    a circle, and ``grad C0 = (grad C(p) . p') grad s*`` with ``grad s* = p' / (|p'|^2 + (p - x) .
    p'')``. The tangent is ``-p' / |p'|`` (clockwise, as the paper's law travels its circle).
    Relative error is the distance over the mean semi-axis ``(a + b) / 2``.
    """

    kind: ClassVar[str] = "ellipse"
    dims: ClassVar[tuple[int, ...]] = (2,)

    semi_major: float = param(2.2, "positive")
    semi_minor: float = param(1.5, "positive")
    newton_steps: int = param(4, "int>=0")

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

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        local = points - field.frame_offset(t)[:, None, :]
        s = np.arctan2(local[..., 1] / self.semi_minor, local[..., 0] / self.semi_major)
        for _ in range(self.newton_steps):
            p, d1, d2 = self._curve(s)
            fp = np.sum(d1 * d1, -1) + np.sum((p - local) * d2, -1)
            s = s - np.where(fp > 1e-12, np.sum((p - local) * d1, -1) / np.maximum(fp, 1e-12), 0.0)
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


@register_scenario
def ellipse_2d() -> Scenario:
    """Not in the paper: the 25-agent swarm of Sec. IV on an ellipse of semi-axes 2.2 and 1.5
    (the walk-through of ``docs/guides/adding.md``)."""
    return Scenario(name="ellipse_2d", target=EllipseTarget())
