"""The paper's vector operators (:mod:`swarm_env.geometry`)."""

from __future__ import annotations

import numpy as np
import pytest

from baselines import laws
from swarm_env import geometry, targets


def test_perp_is_the_papers_quarter_turn():
    """``perp(a, b) = (-b, a)`` (eq. (1)) on batched vectors: orthogonal, same length, and two
    turns point backwards."""
    rng = np.random.default_rng(0)
    v = rng.normal(size=(3, 5, 2))
    p = geometry.perp(v)
    np.testing.assert_array_equal(p[..., 0], -v[..., 1])
    np.testing.assert_array_equal(p[..., 1], v[..., 0])
    np.testing.assert_allclose(np.sum(p * v, axis=-1), 0.0, atol=1e-15)
    np.testing.assert_array_equal(geometry.perp(p), -v)
    np.testing.assert_array_equal(geometry.perp(np.array([1.0, 0.0])), [0.0, 1.0])  # anticlockwise


def test_perp_refuses_a_vector_that_is_not_2d():
    with pytest.raises(ValueError, match=r"2D vectors.*\(4, 3\)"):
        geometry.perp(np.zeros((4, 3)))


def test_one_perp_serves_the_core_and_the_laws():
    """The laws and the targets use the core's operator, not copies of it."""
    assert laws.perp is geometry.perp
    assert targets.perp is geometry.perp
    assert not hasattr(targets, "_perp")
