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
(Section IV, eq. (initsp)) their centre translates with it. A field with no rigid frame (the
carried puffs, whose ``frame_offset`` is zero) leaves them in its fixed frame; on a field that is
not a :class:`~swarm_env.fields.BumpField` the circle's ``C0`` is the field evaluated at the
projection, in numpy. Relative error follows
PAPER_NOTES.md item 8: the paper does not define it.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from swarm_env.checks import got, is_real
from swarm_env.fields import BumpField, StaticField
from swarm_env.geometry import perp
from swarm_env.kernels import circle_target
from swarm_env.parts.base import Need, Part, param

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


@dataclass(frozen=True)
class TargetPart(Part):
    """The base of target kinds: a part (:mod:`swarm_env.parts.base`) that is also what the world
    asks about the boundary.

    A kind implements :meth:`evaluate` (a :class:`TargetSample` at a batch of points),
    :meth:`scale` (the boundary's size, for relative error) and :meth:`coordinate` (the place
    along the boundary, for coverage); it may add observation blocks (:meth:`obs_blocks`) and
    draw its outline (:meth:`draw`). ``fused`` kinds (the circle and sphere) take the compiled
    one-pass step with a bump field; the level set takes it with the carried puffs
    (:func:`swarm_env.world.fused_schedule`).
    """

    family: ClassVar[str] = "target"
    selector: ClassVar[str | None] = "target"
    fused: ClassVar[bool] = False
    # the float64 C - C0 is summed bump by bump (_tanh_difference)
    needs: ClassVar[tuple[Need, ...]] = (Need("field", "bumps", "a field of Gaussian bumps", when="observe_difference"),)

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        raise NotImplementedError

    def scale(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    #: Observe ``C - C0`` as its own block ``C_minus_C0``, computed in float64 (see :meth:`observe`).
    observe_difference: bool = param(False, kw_only=True)

    def check_fields(self) -> None:
        super().check_fields()
        if not isinstance(self.observe_difference, (bool, np.bool_)):
            raise ValueError(f"observe_difference must be True or False, got {self.observe_difference!r}")

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        dim = scenario.agents.dim
        blocks = [("C0", 1), ("grad_C0", dim)]
        return blocks + [("C_minus_C0", 1)] if self.observe_difference else blocks

    def observe(self, world: Any) -> dict[str, np.ndarray]:
        """With ``observe_difference``, the block ``C_minus_C0``: the sensed ``C`` minus ``C0``,
        subtracted in float64 before the observation rounds it to float32. Far from the bumps
        (the expanding circle beyond R of about 5) ``C`` and ``C0`` round to the same float32;
        beyond R of about 7 they are the same float64 too (``C`` is within rounding of
        ``tanh(-3/4)``), so the difference is taken before the tanh (:func:`_tanh_difference`),
        with full relative precision at any R; sensor noise is added to it as sensed."""
        if not self.observe_difference:
            return {}
        s = world.sensing
        return {"C_minus_C0": (np.asarray(s.sensed_c, dtype=np.float64) - s.c
                               + _tanh_difference(world.field, world.positions, s.sample.nearest, world.t))[..., None]}

    def extent(self, t: float) -> float:
        """How far from the origin a drawing must reach to show the boundary at time ``t``."""
        return 2.0

    def metrics(self, world: Any) -> dict[str, np.ndarray]:
        """Figures this target adds to :meth:`swarm_env.world.World.metrics` (each ``(E, ...)``)."""
        return {}

    def view_box(self) -> tuple[float, float, float, float] | None:
        """The 2D region ``(xmin, xmax, ymin, ymax)`` a drawing shows; None: a square around the
        origin that holds the boundary (:meth:`extent`) and the agents."""
        return None


def _unit(v: np.ndarray, fallback_axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors and norms; a zero vector maps to the unit vector of ``fallback_axis``."""
    norm = np.linalg.norm(v, axis=-1)
    safe = norm > _EPS
    unit = np.where(safe[..., None], v / np.where(safe, norm, 1.0)[..., None], 0.0)
    unit[..., fallback_axis] = np.where(safe, unit[..., fallback_axis], 1.0)
    return unit, norm


def check_centre(centre: Any, dim: int, kind: str) -> None:
    """A prescribed target's ``centre``: None (the origin) or ``dim`` finite numbers."""
    if centre is None:
        return
    if not (isinstance(centre, (tuple, list, np.ndarray)) and len(centre) == dim
            and all(is_real(v) and np.isfinite(v) for v in centre)):
        raise ValueError(f"centre of target {kind!r} must be None (the origin) or {dim} finite numbers, got {got(centre)}")


def _tanh_difference(field: Any, points: np.ndarray, targets: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``C(points) - C(targets)`` ``(E, N)`` for the paper's ``C = tanh(F - offset)`` without
    cancellation: ``tanh a - tanh b = sinh(a - b) / (cosh a cosh b)``, with ``F(x) - F(p)`` summed
    bump by bump (each ``F`` is tiny far from the bumps, and their difference keeps its precision)."""
    centres = field.centres_at(t)[:, None]  # (E, 1, M, dim)
    width = field.sigma[:, None] ** 2
    w = field.weights[:, None]

    def bumps(x: np.ndarray) -> np.ndarray:
        return w * np.exp(-np.sum((x[:, :, None] - centres) ** 2, axis=-1) / width)

    at_points, at_targets = bumps(points), bumps(targets)
    df = np.sum(at_points - at_targets, axis=-1)
    fa = np.sum(at_points, axis=-1) - field.offset
    fb = np.sum(at_targets, axis=-1) - field.offset
    return np.sinh(df) / (np.cosh(fa) * np.cosh(fb))


@dataclass(frozen=True)
class CircleTarget(TargetPart):
    """The paper's prescribed circle (2D), optionally expanding.

    ``C0(x) = C(c + R u)`` with ``u = (x - c) / |x - c|`` (Section II: "C0 is the concentration on
    the boundary ... taking x and y on the circle of radius 2"). Its gradient follows from the
    chain rule, ``grad C0 = (R / r) (I - u u^T) grad C(c + R u)``. The radius grows as
    ``R(t) = target_radius + v0 t`` (Section II's expanding boundary, ``v0 = 2``); ``centre``
    (None: the origin) moves with the field's frame.

    In 2D the tangent is ``perp(-u)``, the direction the paper's law ``perp(grad C)`` travels on a
    field that falls outwards (clockwise here). In 3D a sphere has no preferred tangent: zero.
    """

    kind: ClassVar[str] = "circle"
    dims: ClassVar[tuple[int, ...]] = (2,)
    fused: ClassVar[bool] = True

    target_radius: float = param(2.0, "positive")
    centre: tuple[float, ...] | None = param(None)
    v0: float = param(0.0, "finite")

    def __post_init__(self) -> None:
        object.__setattr__(self, "_static_centres", {})

    def _dim_message(self, dim: int) -> str:
        if self.kind == "circle":
            return f"target 'circle' lives in 2D, but dim={dim}; use 'sphere' in 3D"
        return super()._dim_message(dim)

    def validate(self, scenario: Any) -> None:
        """The radius ``R0 + v0 t`` must stay positive for the whole episode."""
        super().validate(scenario)
        check_centre(self.centre, scenario.agents.dim, self.kind)
        horizon = scenario.agents.max_cycles * scenario.agents.dt
        if self.target_radius + self.v0 * horizon <= 0:
            raise ValueError(
                f"v0={self.v0!r} shrinks the target radius R0 + v0 t (R0 = target_radius = {self.target_radius!r}) "
                f"to zero at t = {self.target_radius / -self.v0:.6g}, before the episode ends at "
                f"t = max_cycles * dt = {horizon:.6g}; use v0 > {-self.target_radius / horizon:.6g}, "
                "a larger target_radius, or fewer max_cycles"
            )

    def radius_at(self, t: np.ndarray) -> np.ndarray:
        """Radius ``R0 + v0 t`` at times ``t`` ``(E,)`` (read-only when the circle does not grow)."""
        if self.v0 == 0:
            cache = self._static_centres
            key = ("radius", t.shape[0])
            if key not in cache:
                cache[key] = np.full(t.shape[0], float(self.target_radius))
                cache[key].flags.writeable = False
            return cache[key]
        return self.target_radius + self.v0 * t

    def scale(self, t: np.ndarray) -> np.ndarray:
        """The boundary's size for relative error: its radius, ``(E,)``."""
        return self.radius_at(t)

    def centre_at(self, field: BumpField, t: np.ndarray) -> np.ndarray:
        """Centre ``(E, dim)`` at times ``t``: it moves with the field's frame (a field without a
        ``motion``, as the carried puffs, has a fixed one)."""
        if isinstance(getattr(field, "motion", StaticField()), StaticField):
            cache = self._static_centres  # one contiguous (E, dim) array per batch size
            if t.shape[0] not in cache:
                cache[t.shape[0]] = np.tile(self._origin(field.dim), (t.shape[0], 1))
            return cache[t.shape[0]]
        return self._origin(field.dim) + field.frame_offset(t)

    def _origin(self, dim: int) -> np.ndarray:
        return np.zeros(dim) if self.centre is None else np.asarray(self.centre, dtype=float)

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        c = self.centre_at(field, t)
        radius = self.radius_at(t)
        if not isinstance(field, BumpField):
            return self._evaluate_any(field, points, t, c, radius)
        # the projection, C0 and grad C0 are one compiled pass (swarm_env.kernels.circle_target)
        level, level_grad, nearest, distance, tangent = circle_target(
            points, c, radius, field.centres_at(t), field.sigma, field.weights, field.offset
        )
        return TargetSample(level=level, level_grad=level_grad, nearest=nearest, distance=distance, tangent=tangent)

    def _evaluate_any(self, field: Any, points: np.ndarray, t: np.ndarray, c: np.ndarray,
                      radius: np.ndarray) -> TargetSample:
        """:meth:`evaluate` on a field that is not a bump field (the carried puffs): the same
        projection and chain rule as :func:`swarm_env.kernels.circle_target`, with ``C`` and
        ``grad C`` from the field's own ``evaluate`` at the projected points."""
        rel = points - c[:, None, :]
        r = np.linalg.norm(rel, axis=-1)
        u, _ = _unit(rel)  # the projection of the centre is undefined: the first axis, zero gradient
        ratio = np.where(r > _EPS, radius[:, None] / np.where(r > _EPS, r, 1.0), 0.0)
        nearest = c[:, None, :] + radius[:, None, None] * u
        level, g = field.evaluate(nearest, t)
        level_grad = ratio[..., None] * (g - np.sum(g * u, axis=-1, keepdims=True) * u)
        tangent = np.stack([u[..., 1], -u[..., 0]], axis=-1) if u.shape[-1] == 2 else np.zeros_like(u)
        return TargetSample(level=level, level_grad=level_grad, nearest=nearest, distance=np.abs(r - radius[:, None]),
                            tangent=tangent)

    def coordinate(self, field: BumpField, sample: TargetSample, t: np.ndarray) -> np.ndarray:
        """Place along the boundary in ``[0, 1)``: in 2D the angle, increasing along the tangent;
        in 3D the azimuth."""
        rel = sample.nearest - self.centre_at(field, t)[:, None, :]
        angle = np.arctan2(rel[..., 1], rel[..., 0]) / (2 * np.pi)
        return np.mod(-angle if rel.shape[-1] == 2 else angle, 1.0)

    def extent(self, t: float) -> float:
        return float(self.target_radius + self.v0 * t)

    def draw(self, ax: Any, world: Any, e: int, extent: float = 0.0) -> None:
        field, t = world.env_field(e), world.t[e : e + 1]
        centre, r = self.centre_at(field, t)[0], float(self.radius_at(t)[0])
        if centre.shape[0] == 2:
            th = np.linspace(0, 2 * np.pi, 200)
            ax.plot(centre[0] + r * np.cos(th), centre[1] + r * np.sin(th), "r--", lw=1.2, label="target")
        else:
            draw_sphere(ax, centre, r)


@dataclass(frozen=True)
class SphereTarget(CircleTarget):
    """The paper's sphere (Section V): the circle's construction in 3D, radius ``target_radius``."""

    kind: ClassVar[str] = "sphere"
    dims: ClassVar[tuple[int, ...]] = (3,)


def draw_sphere(ax: Any, centre: np.ndarray, r: float) -> None:
    """A wireframe sphere on 3D axes."""
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 30), np.linspace(0, np.pi, 15))
    ax.plot_wireframe(
        centre[0] + r * np.cos(u) * np.sin(v), centre[1] + r * np.sin(u) * np.sin(v), centre[2] + r * np.cos(v),
        color="0.7", linewidth=0.3,
    )


def viviani_curve(phi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (exquisite): ``(cos^2 phi, cos phi sin phi, sin phi)`` and its first two derivatives."""
    c, s = np.cos(phi), np.sin(phi)
    point = np.stack([c * c, c * s, s], axis=-1)
    d1 = np.stack([-2 * c * s, c * c - s * s, c], axis=-1)
    d2 = np.stack([-2 * (c * c - s * s), -4 * c * s, -s], axis=-1)
    return point, d1, d2


@dataclass(frozen=True)
class CurveTarget(TargetPart):
    """The paper's curve on the sphere (eq. (exquisite)), scaled by ``radius`` about ``centre``.

    ``C0(x) = C(p(x))`` where ``p(x) = centre + radius * curve(phi*(x))`` is the nearest point of
    the curve (Section V: "evaluating C0 at x, y and z given by (exquisite)"). ``phi*`` is found
    on a table of ``samples`` points and refined by Newton steps on ``(p - x) . p' = 0``; its
    gradient ``grad phi* = p' / (|p'|^2 + (p - x) . p'')`` gives
    ``grad C0 = (grad C(p) . p') grad phi*``.

    Adds the blocks ``curve_offset`` and ``curve_tangent`` (``dim`` each): the paper assumes "each
    agent has the position of the boundary" (Section I), and a point on the sphere does not say
    where a curve on it lies.
    """

    kind: ClassVar[str] = "curve"
    dims: ClassVar[tuple[int, ...]] = (3,)

    target_radius: float = param(1.0, "positive")
    centre: tuple[float, float, float] | None = param((0.0, 0.0, 0.0))
    samples: int = param(512, "int>=8")
    newton_steps: int = param(3, "int>=0")

    @property
    def radius(self) -> float:
        return self.target_radius

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        check_centre(self.centre, scenario.agents.dim, self.kind)

    def _origin(self) -> np.ndarray:
        """The centre at ``t = 0`` (None, as a circle's carried over by ``target="curve"``: the origin)."""
        return np.zeros(3) if self.centre is None else np.asarray(self.centre, dtype=float)

    def scale(self, t: np.ndarray) -> np.ndarray:
        return np.full(t.shape, self.radius)

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        dim = scenario.agents.dim
        return super().obs_blocks(scenario) + [("curve_offset", dim), ("curve_tangent", dim)]

    def extent(self, t: float) -> float:
        return float(self.radius)

    def draw(self, ax: Any, world: Any, e: int, extent: float = 0.0) -> None:
        centre = self._origin() + world.env_field(e).frame_offset(world.t[e : e + 1])[0]
        draw_sphere(ax, centre, self.radius)
        curve = centre + self.radius * viviani_curve(np.linspace(0, 2 * np.pi, 300))[0]
        ax.plot(curve[:, 0], curve[:, 1], curve[:, 2], "r-", lw=1.5)

    def _table(self) -> tuple[np.ndarray, np.ndarray]:
        phi = np.linspace(0.0, 2 * np.pi, self.samples, endpoint=False)
        return phi, self.radius * viviani_curve(phi)[0]

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        c = self._origin() + field.frame_offset(t)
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


@functools.lru_cache(maxsize=64)
def _constant(shape: tuple[int, ...], value: float) -> np.ndarray:
    """A read-only array of ``shape`` filled with ``value`` (the level set's constant blocks,
    built once per shape instead of at every step)."""
    out = np.full(shape, float(value))
    out.flags.writeable = False
    return out


@dataclass(frozen=True)
class LevelSetTarget(TargetPart):
    """A plain level set ``C = c0`` of any field (the random-field training task).

    ``C0 = c0`` everywhere, so ``grad C0 = 0``. The nearest point is found by ``newton_steps``
    steps of ``x <- x - (C - c0) grad C / |grad C|^2`` (each step at most ``max_step`` long), and
    the distance is the length of that path's chord. Relative error divides it by
    ``level_scale`` (default 2, the radius of the paper's circle, so figures compare with the paper
    scenarios). The tangent is ``perp(grad C) / |grad C|`` in 2D (the paper's direction of travel),
    zero in 3D, taken where the last step starts: the field is evaluated ``newton_steps`` times
    (the first at the agent, which the carried puffs read from the world's own evaluation there),
    none at the end point. A field with ``level_set(points, t, c0, newton_steps, max_step)`` (the carried
    puffs, :meth:`swarm_env.puffs.PuffField.level_set`) does the same steps compiled.
    """

    kind: ClassVar[str] = "level_set"

    c0: float = param(0.0, "finite")
    level_scale: float = param(2.0, "positive")
    newton_steps: int = param(3, "int>=0")
    max_step: float = param(0.5, "positive")
    metric_box: tuple[float, float, float, float] | None = param(None)
    metric_grid: int = param(96, "int>=8")

    def validate(self, scenario: Any) -> None:
        super().validate(scenario)
        box = self.metric_box
        if box is not None and not (
            isinstance(box, (tuple, list)) and len(box) == 4 and all(is_real(v) and np.isfinite(v) for v in box)
            and box[0] < box[1] and box[2] < box[3]
        ):
            raise ValueError(f"metric_box must be None or (xmin, xmax, ymin, ymax) finite with xmin < xmax and ymin < ymax, "
                             f"got {got(box)}")

    def metrics(self, world: Any) -> dict[str, np.ndarray]:
        """Per-component figures of :mod:`swarm_env.components` (2D), on a ``metric_grid`` grid
        over ``metric_box`` (``(xmin, xmax, ymin, ymax)``; None: the square of ``domain_radius``,
        at most 5)."""
        if world.dim != 2:
            return {}
        from swarm_env.components import level_set_components

        r = min(float(world.config.agents.domain_radius), 5.0)
        box = self.metric_box if self.metric_box is not None else (-r, r, -r, r)
        return level_set_components(world, self.c0, box, self.metric_grid)

    def scale(self, t: np.ndarray) -> np.ndarray:
        return _constant(t.shape, self.level_scale)

    def view_box(self) -> tuple[float, float, float, float] | None:
        return self.metric_box

    def draw(self, ax: Any, world: Any, e: int, extent: float = 2.0) -> None:
        if world.dim != 2:
            return
        box = self.metric_box or (-extent, extent, -extent, extent)
        xx, yy = np.meshgrid(np.linspace(box[0], box[1], 160), np.linspace(box[2], box[3], 160))
        pts = np.stack([xx.ravel(), yy.ravel()], axis=-1)[None]
        c, _ = world.env_field(e).evaluate(pts, world.t[e : e + 1])
        ax.contour(xx, yy, c[0].reshape(xx.shape), levels=[self.c0], colors="r", linestyles="--", linewidths=1.2)

    def evaluate(self, field: BumpField, points: np.ndarray, t: np.ndarray) -> TargetSample:
        if hasattr(field, "level_set"):  # a field with a compiled projection (the carried puffs)
            nearest, distance, tangent = field.level_set(points, t, self.c0, self.newton_steps, self.max_step)
            return TargetSample(level=_constant(points.shape[:-1], self.c0), level_grad=_constant(points.shape, 0.0),
                                nearest=nearest, distance=distance, tangent=tangent)
        x = points
        c, g = field.evaluate(x, t)
        for k in range(self.newton_steps):
            if k > 0:
                c, g = field.evaluate(x, t)
            g2 = np.sum(g * g, axis=-1)
            step = np.where((g2 > _EPS)[..., None], ((c - self.c0) / np.maximum(g2, _EPS))[..., None] * g, 0.0)
            length = np.linalg.norm(step, axis=-1, keepdims=True)
            step = step * np.minimum(1.0, self.max_step / np.maximum(length, _EPS))
            x = x - step
        # the tangent where the last step starts: within |step| of the end point, where the
        # field is not evaluated again (one evaluation fewer per step; at the boundary the last
        # step is below 1e-8)
        tangent = _unit(perp(g))[0] if x.shape[-1] == 2 else np.zeros_like(x)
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
        if sample.nearest.shape[-1] != 2:
            return np.zeros(sample.distance.shape)
        rel = sample.nearest - field.centres_at(t).mean(axis=1)[:, None, :]
        return np.mod(-np.arctan2(rel[..., 1], rel[..., 0]) / (2 * np.pi), 1.0)


Target = TargetPart
