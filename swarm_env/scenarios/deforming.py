"""The paper's 3D moving case with a deforming sphere (Sec. V, after eq. (initsp)): a target kind
and its scenario, in one file.

How the deformation was read from the text. The paper moves the 3D field by eq. (initsp),
``(A0 cos(2 pi t/40), A0 cos(2 pi t/30), A0 cos(2 pi t/20))``, and says its figure "is very
similar to Fig. 10 with the exception that the sphere undergoes slight deformations in time due
to the motions given in (initsp)". It gives no formula for the deformation. A translated sphere
is not deformed (that reading is ``paper_3d_time_varying``), so here the sphere moves with the
field's frame and each of its axes is stretched by the same motion: semi-axes
``R (1 + A0 cos(2 pi t/40))``, ``R (1 + A0 cos(2 pi t/30))``, ``R (1 + A0 cos(2 pi t/20))``, a
slight deformation (10% at A0 = 0.1) due to the motions of eq. (initsp).

Another reading was measured and rejected: keeping ``C0`` of the unmoved field while the field
moves makes the boundary ``C(x, t) = C0(x)`` move by 12% of the radius (median over directions)
at t = 5 and 28% at t = 10, not a slight deformation.

``C0`` is ``C`` at the radial projection on the ellipsoid, as for the paper's sphere; the error is
the distance along the ray to the ellipsoid, over ``R`` (for a slight deformation it is the
distance to the surface to first order).
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

import numpy as np

from swarm_env.fields import BumpField
from swarm_env.parts import Agents, GridLinks, PaperField, Proximity, SphereGridStart, TargetPart, param
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario
from swarm_env.targets import TargetSample, draw_sphere


@dataclasses.dataclass(frozen=True)
class DeformingSphereTarget(TargetPart):
    """The sphere of radius ``R = target_radius`` with its axes stretched by ``1 + A0 cos(2 pi t /
    T_k)``, ``A0 = deformation_amplitude`` and ``T = deformation_periods`` (eq. (initsp)'s 0.1
    and 40, 30, 20), its centre moving with the field's frame (module docstring).

    With ``D = diag(1/a^2, 1/b^2, 1/c^2)`` the ellipsoid's radius along ``u`` is ``r_e = (u^T D
    u)^(-1/2)``; ``C0(x) = C(r_e(u) u)``, and the chain rule gives ``grad C0 = (I - u u^T)
    (r_e g - r_e^3 (D u)(u . g)) / r`` with ``g = grad C(r_e u)``. The distance is
    ``abs(r - r_e)``. No preferred tangent (zero).
    """

    kind: ClassVar[str] = "deforming_sphere"
    dims: ClassVar[tuple[int, ...]] = (3,)

    target_radius: float = param(1.0, "positive")
    deformation_amplitude: float = param(0.1, "finite")
    deformation_periods: tuple[float, float, float] = param((40.0, 30.0, 20.0))

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        periods = self.deformation_periods
        if not (isinstance(periods, tuple) and len(periods) == 3 and all(isinstance(p, (int, float)) and p > 0 for p in periods)):
            raise ValueError(f"deformation_periods must be a tuple of 3 positive numbers, got {periods!r}")
        if abs(self.deformation_amplitude) >= 1:
            raise ValueError(
                "deformation_amplitude must lie in (-1, 1) (the axes are R (1 + amplitude cos ...)), "
                f"got {self.deformation_amplitude!r}"
            )

    def axes(self, field: BumpField, t: np.ndarray) -> np.ndarray:
        """Semi-axes ``(E, 3)`` at times ``t``."""
        periods = np.asarray(self.deformation_periods, dtype=float)
        return self.target_radius * (1.0 + self.deformation_amplitude * np.cos(2 * np.pi * t[:, None] / periods))

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        centre = field.frame_offset(t)[:, None, :]
        local = points - centre
        r = np.maximum(np.linalg.norm(local, axis=-1), 1e-12)
        u = local / r[..., None]
        d = 1.0 / self.axes(field, t)[:, None, :] ** 2
        r_e = 1.0 / np.sqrt(np.sum(d * u * u, axis=-1))
        level, g = field.evaluate(r_e[..., None] * u + centre, t)
        inner = r_e[..., None] * g - (r_e**3)[..., None] * (d * u) * np.sum(u * g, axis=-1, keepdims=True)
        level_grad = (inner - np.sum(inner * u, axis=-1, keepdims=True) * u) / r[..., None]
        return TargetSample(
            level=level,
            level_grad=level_grad,
            nearest=r_e[..., None] * u + centre,
            distance=np.abs(r - r_e),
            tangent=np.zeros_like(points),
        )

    def scale(self, t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, float(self.target_radius))

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        """The azimuth of the nearest point about the centre, in ``[0, 1)``."""
        rel = sample.nearest - field.frame_offset(t)[:, None, :]
        return np.mod(np.arctan2(rel[..., 1], rel[..., 0]) / (2 * np.pi), 1.0)

    def extent(self, t: float) -> float:
        return float(self.target_radius) * 1.2

    def draw(self, ax: Any, world: Any, e: int, extent: float = 0.0) -> None:
        draw_sphere(ax, world.env_field(e).frame_offset(world.t[e : e + 1])[0], self.target_radius)


@register_scenario
def paper_3d_deforming() -> Scenario:
    """The surface swarm of ``paper_3d_surface`` on the 3D field moved by eq. (initsp), A0 = 0.1,
    tracking the deforming sphere ``C(x, t) = C(R u, 0)`` (Sec. V: "the sphere undergoes slight
    deformations in time due to the motions given in (initsp)"; the module says how this was
    read)."""
    return Scenario(
        name="paper_3d_deforming",
        agents=Agents(dim=3, n_agents=125, domain_radius=3.0, named_agent=2 * 25 + 4),
        field=PaperField(A0=0.1),
        target=DeformingSphereTarget(),
        start=SphereGridStart(start_radius=0.8, grid_shape=(5, 25)),
        topology=GridLinks(grid_shape=(5, 25)),
        sensing=Proximity(sensing_radius=0.3),
    )
