"""The field of eqs. (confunction)/(concfunction): values and analytic gradients."""

import numpy as np
import pytest

from swarm_env.fields import concentration, paper_field, paper_translation

# typed in from the paper (not imported from the code): the bump centres of eq. (confunction) and
# eq. (concfunction), sigma = 1 and the offset 3/4 of C = tanh(F - 3/4)
PAPER_2D = [(1.0, 0.0), (0.0, -0.5), (-1.5, 0.5), (0.15, 1.0)]
PAPER_3D = [(1.0, 0.0, -1.0), (0.0, -0.5, 0.5), (-1.5, 0.5, 0.0), (0.15, 1.0, -0.5)]


def _fd_grad(fn, x, eps=1e-6):
    grads = []
    for d in range(x.shape[-1]):
        step = np.zeros_like(x)
        step[..., d] = eps
        grads.append((fn(x + step) - fn(x - step)) / (2 * eps))
    return np.stack(grads, axis=-1)


@pytest.mark.parametrize("dim,centres", [(2, PAPER_2D), (3, PAPER_3D)])
def test_value_matches_the_paper_formula(dim, centres):
    """C = tanh(sum_i exp(-|x - x_i|^2 / 1.0^2) - 3/4) at points spread over the bumps: a wrong
    centre, width or offset moves some of these values by far more than the tolerance."""
    pts = np.random.default_rng(dim).uniform(-2.0, 2.0, (64, dim))
    f = sum(np.exp(-np.sum((pts - np.array(c)) ** 2, axis=-1) / 1.0**2) for c in centres)
    c, _ = paper_field(dim, 1).evaluate(pts[None], np.zeros(1))
    np.testing.assert_allclose(c[0], np.tanh(f - 3 / 4), atol=1e-12)
    mutated = [tuple(v + (0.05 if k == 0 else 0.0) for k, v in enumerate(ctr)) for ctr in centres[:1]] + centres[1:]
    f_wrong = sum(np.exp(-np.sum((pts - np.array(c)) ** 2, axis=-1)) for c in mutated)
    assert np.abs(c[0] - np.tanh(f_wrong - 3 / 4)).max() > 1e-3  # the check can tell a centre 0.05 off


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("amplitude", [0.0, 0.15])
def test_gradient_matches_finite_differences(dim, amplitude):
    rng = np.random.default_rng(dim)
    field = paper_field(dim, 2, paper_translation(amplitude, dim) if amplitude else None)
    t = np.array([0.7, 3.1])
    pts = rng.uniform(-2.5, 2.5, (2, 30, dim))
    _, grad = field.evaluate(pts, t)
    fd = _fd_grad(lambda p: field.evaluate(p, t)[0], pts)
    np.testing.assert_allclose(grad, fd, atol=1e-7)


def test_translation_moves_the_field_rigidly():
    a0 = 0.1
    moving = paper_field(2, 1, paper_translation(a0, 2))
    static = paper_field(2, 1)
    t = np.array([5.0])
    shift = np.array([a0 * np.cos(2 * np.pi * 5 / 40), a0 * np.sin(2 * np.pi * 5 / 30)])
    pts = np.random.default_rng(0).normal(size=(1, 10, 2))
    np.testing.assert_allclose(moving.evaluate(pts + shift, t)[0], static.evaluate(pts, t)[0], atol=1e-12)


@pytest.mark.parametrize("t", [0.0, 7.0, 13.3, 26.0])
def test_translation_3d_is_eq_initsp(t):
    """eq. (initsp): x = A0 cos(2 pi t/40), y = A0 cos(2 pi t/30), z = A0 cos(2 pi t/20)."""
    a0 = 0.2
    offset = paper_translation(a0, 3).frame_offset(np.array([t]), 3)[0]
    expected = [a0 * np.cos(2 * np.pi * t / 40), a0 * np.cos(2 * np.pi * t / 30), a0 * np.cos(2 * np.pi * t / 20)]
    np.testing.assert_allclose(offset, expected, atol=1e-15)


@pytest.mark.parametrize("t", [0.0, 7.0, 13.3, 26.0])
def test_translation_2d_is_section_iv(t):
    """Section IV: x = A0 cos(2 pi t/40), y = A0 sin(2 pi t/30)."""
    a0 = 0.15
    offset = paper_translation(a0, 2).frame_offset(np.array([t]), 2)[0]
    np.testing.assert_allclose(offset, [a0 * np.cos(2 * np.pi * t / 40), a0 * np.sin(2 * np.pi * t / 30)], atol=1e-15)


def test_far_field_gradient_vanishes_without_nan():
    field = paper_field(2, 1)
    c, g = field.evaluate(np.array([[[50.0, -60.0]]]), np.zeros(1))
    assert np.isfinite(c).all() and np.isfinite(g).all()
    assert np.abs(g).max() < 1e-12


def test_concentration_batches_independently():
    rng = np.random.default_rng(1)
    centres = rng.normal(size=(3, 4, 2))
    sigma = rng.uniform(0.5, 1.5, (3, 4))
    weights = np.ones((3, 4))
    pts = rng.normal(size=(3, 5, 2))
    c, _ = concentration(pts, centres, sigma, weights, 0.75)
    c1, _ = concentration(pts[1:2], centres[1:2], sigma[1:2], weights[1:2], 0.75)
    np.testing.assert_allclose(c[1:2], c1)


def test_field_matches_numpy_to_rounding_on_many_points():
    """The compiled field (its own vectorisable exp and tanh) against numpy's, in 2D and 3D,
    random widths and heights, near and far from the bumps."""
    rng = np.random.default_rng(7)
    for dim in (2, 3):
        centres = rng.uniform(-1, 1, (3, 5, dim))
        sigma = rng.uniform(0.3, 1.5, (3, 5))
        weights = rng.uniform(0.2, 2.0, (3, 5))
        pts = rng.normal(0.0, 2.0, (3, 41, dim)) * rng.choice([0.1, 1.0, 10.0], (3, 41, 1))
        c, grad = concentration(pts, centres, sigma, weights, 0.75)
        diff = pts[:, :, None, :] - centres[:, None, :, :]
        bumps = weights[:, None, :] * np.exp(-np.sum(diff**2, axis=-1) / sigma[:, None, :] ** 2)
        ref_c = np.tanh(bumps.sum(axis=-1) - 0.75)
        ref_grad = (1 - ref_c**2)[..., None] * np.sum(
            bumps[..., None] * (-2 * diff / sigma[:, None, :, None] ** 2), axis=2
        )
        np.testing.assert_allclose(c, ref_c, rtol=0, atol=2e-15)
        np.testing.assert_allclose(grad, ref_grad, rtol=1e-13, atol=1e-15)


def test_compiled_exp_and_tanh_are_within_an_ulp_or_two():
    from numba import njit

    from swarm_env.kernels import _exp, _tanh

    @njit
    def both(x, e, t):
        for i in range(x.shape[0]):
            e[i] = _exp(x[i])
            t[i] = _tanh(x[i])

    x = np.concatenate([np.linspace(-708, 709, 20001), np.random.default_rng(0).normal(0, 3, 20000), [0.0, -0.0, 1e-300]])
    e, t = np.empty_like(x), np.empty_like(x)
    both(x, e, t)
    assert np.max(np.abs(e - np.exp(x)) / np.exp(x)) <= 2.3e-16  # 1 ulp
    assert np.max(np.abs(t - np.tanh(x))) <= 4.5e-16
    big = np.abs(x) > 1e-15  # below that the absolute error allows a zero
    assert np.all(np.abs(t) <= 1.0) and np.all(np.sign(t[big]) == np.sign(np.tanh(x[big])))
