"""Targets: C0, its gradient, nearest points and distances."""

import numpy as np
import pytest

from swarm_env.fields import paper_field, paper_translation
from swarm_env.targets import CircleTarget, CurveTarget, LevelSetTarget, viviani_curve


def _fd_grad(fn, x, eps=1e-6):
    out = []
    for d in range(x.shape[-1]):
        step = np.zeros_like(x)
        step[..., d] = eps
        out.append((fn(x + step) - fn(x - step)) / (2 * eps))
    return np.stack(out, axis=-1)


@pytest.mark.parametrize(
    "dim,target,amplitude",
    [
        (2, CircleTarget(2.0, (0.0, 0.0)), 0.0),
        (2, CircleTarget(2.0, (0.0, 0.0), v0=2.0), 0.0),
        (2, CircleTarget(2.0, (0.0, 0.0)), 0.15),
        (3, CircleTarget(1.0, (0.0, 0.0, 0.0)), 0.1),
        (3, CurveTarget(), 0.0),
        (3, CurveTarget(), 0.1),
    ],
)
def test_level_gradient_matches_finite_differences(dim, target, amplitude):
    rng = np.random.default_rng(3)
    field = paper_field(dim, 1, paper_translation(amplitude, dim) if amplitude else None)
    t = np.array([1.3])
    # stay away from the centre and (for the curve) from points equidistant to two branches
    pts = rng.uniform(-1.5, 1.5, (1, 40, dim))
    pts = pts[:, np.linalg.norm(pts[0], axis=-1) > 0.3]
    sample = target.evaluate(field, pts, t)
    fd = _fd_grad(lambda p: target.evaluate(field, p, t).level, pts)
    if isinstance(target, CurveTarget):
        # the nearest-point map jumps across the medial set; compare where it is smooth
        smooth = np.abs(fd).max(axis=-1) < 50
        np.testing.assert_allclose(sample.level_grad[smooth], fd[smooth], atol=1e-5)
        assert smooth.mean() > 0.8
    else:
        np.testing.assert_allclose(sample.level_grad, fd, atol=1e-6)


def test_circle_level_is_c_on_the_radial_projection_and_distance_is_radial():
    field = paper_field(2, 1)
    target = CircleTarget(2.0, (0.0, 0.0))
    x = np.array([[[0.3, 0.4]]])
    sample = target.evaluate(field, x, np.zeros(1))
    p = np.array([[[1.2, 1.6]]])  # 2 * (0.3, 0.4) / 0.5
    np.testing.assert_allclose(sample.nearest, p)
    assert sample.level[0, 0] == pytest.approx(field.evaluate(p, np.zeros(1))[0][0, 0])
    assert sample.distance[0, 0] == pytest.approx(1.5)


def test_circle_moves_with_the_translating_field():
    field = paper_field(2, 1, paper_translation(0.1, 2))
    target = CircleTarget(2.0, (0.0, 0.0))
    t = np.array([10.0])
    centre = field.frame_offset(t)[0]
    on = centre + np.array([2.0, 0.0])
    assert target.evaluate(field, on[None, None], t).distance[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_expanding_circle_radius():
    target = CircleTarget(2.0, (0.0, 0.0), v0=2.0)
    np.testing.assert_allclose(target.radius_at(np.array([0.0, 1.5])), [2.0, 5.0])


def test_curve_nearest_point_matches_dense_search():
    field = paper_field(3, 1)
    target = CurveTarget()
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(1, 50, 3))
    pts = pts / np.linalg.norm(pts, axis=-1, keepdims=True) * rng.uniform(0.6, 1.3, (1, 50, 1))
    dense = viviani_curve(np.linspace(0, 2 * np.pi, 200_000, endpoint=False))[0]
    brute = np.sqrt(((pts[0, :, None, :] - dense[None]) ** 2).sum(-1)).min(axis=1)
    sample = target.evaluate(field, pts, np.zeros(1))
    np.testing.assert_allclose(sample.distance[0], brute, atol=1e-6)
    # the nearest point lies on the unit sphere, the curve's home
    np.testing.assert_allclose(np.linalg.norm(sample.nearest[0], axis=-1), 1.0, atol=1e-9)


def test_level_set_distance_on_a_single_bump_is_radial():
    # one bump of width 1: C = tanh(exp(-r^2) - 0.75) = 0 at r = sqrt(ln(4/3))
    field = paper_field(2, 1)
    field.centres = np.zeros((1, 1, 2))
    field.sigma = np.ones((1, 1))
    field.weights = np.ones((1, 1))
    target = LevelSetTarget(c0=0.0, newton_steps=8)
    r0 = np.sqrt(np.log(4 / 3))
    x = np.array([[[0.8, 0.0], [0.0, -0.3]]])
    sample = target.evaluate(field, x, np.zeros(1))
    np.testing.assert_allclose(sample.distance[0], [0.8 - r0, r0 - 0.3], atol=1e-6)


def test_c_minus_c0_keeps_its_precision_where_c_and_c0_are_the_same_float64():
    """On the expanding circle at R = 7.5, C = tanh(F - 3/4) and C0 = tanh(F0 - 3/4) are the same
    float64 (F, F0 ~ 1e-20); the block must still be C - C0, i.e. sech^2(3/4) (F - F0) to first
    order (F, F0 summed here from the field's bumps, F = sum w exp(-|x - c|^2 / sigma^2))."""
    import numpy as np

    from swarm_env import World, make_config

    world = World(make_config("paper_2d_expanding"), num_envs=1)
    world.reset(seed=0)
    world.t[:] = 2.75  # R = 2 + 2 t = 7.5
    world.positions[:] = world.positions / np.linalg.norm(world.positions, axis=-1, keepdims=True) * 7.6
    world._sense()
    s = world.sensing
    assert np.all(s.c == s.sample.level)  # what made the plain float64 difference 0

    def f(points):
        fld = world.field
        d2 = np.sum((points[0][:, None] - fld.centres_at(world.t)[0][None]) ** 2, axis=-1)
        return np.sum(fld.weights[0] * np.exp(-d2 / fld.sigma[0] ** 2), axis=-1)

    expected = (f(world.positions) - f(s.sample.nearest)) / np.cosh(0.75) ** 2
    block = world.observe()[0, :, world.layout["C_minus_C0"]][:, 0]
    assert np.all(expected != 0)
    np.testing.assert_allclose(block, expected, rtol=1e-5)
