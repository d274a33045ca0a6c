"""The deforming sphere of paper_3d_deforming (swarm_env/scenarios/deforming.py)."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env import World, make_config
from swarm_env.scenarios.deforming import DeformingSphereTarget


def _world(**overrides) -> World:
    world = World(make_config("paper_3d_deforming", **overrides))
    world.reset(seed=0)
    return world


def test_axes_follow_the_motion_of_eq_initsp() -> None:
    """Semi-axes R (1 + A0 cos(2 pi t / T)), A0 = 0.1 and T = 40, 30, 20 typed in from eq. (initsp)."""
    world = _world()
    t = np.array([0.0, 7.5, 10.0])
    expected = np.stack([1 + 0.1 * np.cos(2 * np.pi * t / 40), 1 + 0.1 * np.cos(2 * np.pi * t / 30),
                         1 + 0.1 * np.cos(2 * np.pi * t / 20)], axis=-1)
    np.testing.assert_allclose(world.target.axes(world.field, t), expected, rtol=1e-12)
    assert not np.allclose(expected[1], expected[1][0])  # a deformation, not a scaling


def test_points_on_the_ellipsoid_have_zero_distance_and_c_equals_c0() -> None:
    world = _world()
    target, field = world.target, world.field
    t = np.array([7.5])
    rng = np.random.default_rng(1)
    u = rng.normal(size=(1, 64, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    axes = target.axes(field, t)[:, None, :]
    on = u / np.sqrt(np.sum(u * u / axes**2, axis=-1, keepdims=True)) + field.frame_offset(t)[:, None, :]
    sample = target.evaluate(field, on, t)
    assert sample.distance.max() < 1e-12
    c, _ = field.evaluate(on, t)
    np.testing.assert_allclose(sample.level, c, rtol=1e-12)
    # and 10% inside each point, the error is 10% of its ellipsoid radius over R = 1
    inside = field.frame_offset(t)[:, None, :] + 0.9 * (on - field.frame_offset(t)[:, None, :])
    radius = np.linalg.norm(on - field.frame_offset(t)[:, None, :], axis=-1)
    np.testing.assert_allclose(target.evaluate(field, inside, t).distance, 0.1 * radius, rtol=1e-9)


def test_grad_c0_matches_finite_differences() -> None:
    world = _world()
    target, field = world.target, world.field
    t = np.array([5.0])
    x = np.random.default_rng(2).uniform(-0.9, 0.9, size=(1, 16, 3))
    grad = target.evaluate(field, x, t).level_grad
    eps = 1e-6
    for k in range(3):
        dx = np.zeros(3)
        dx[k] = eps
        fd = (target.evaluate(field, x + dx, t).level - target.evaluate(field, x - dx, t).level) / (2 * eps)
        np.testing.assert_allclose(grad[..., k], fd, rtol=1e-5, atol=1e-8)


def test_bad_deformation_is_refused_by_name() -> None:
    with pytest.raises(ValueError, match=r"deformation_amplitude must lie in \(-1, 1\).*got 1.5"):
        make_config("paper_3d_deforming", deformation_amplitude=1.5)
    with pytest.raises(ValueError, match=r"deformation_periods must be a tuple of 3 positive numbers"):
        make_config("paper_3d_deforming", deformation_periods=(40.0, 30.0))
    assert DeformingSphereTarget().kind == "deforming_sphere"
