"""The paper's motion laws, each written once, on batched numpy arrays.

Every function takes what an agent observes (its own ``C``, ``grad C``, ``C0``, ``grad C0``, the
relative positions of its links and of its proximity neighbours) with any leading batch
dimensions ``(...)`` and returns a velocity term shaped ``(..., dim)``. The policies in
:mod:`baselines.policies` only add these terms up; nothing here reads the world.

| function | paper | term |
| --- | --- | --- |
| :func:`perp` | eq. (1) | ``perp(a, b) = (-b, a)``, the core's :func:`swarm_env.geometry.perp` |
| :func:`goal_potential` | Sec. II | ``P = (C - C0)^2`` |
| :func:`goal_descent` | eq. (1) (rateequations) | ``-k_p grad P``, ``grad P = 2 (C - C0) g`` |
| :func:`tangential_term` | eq. (1) | ``omega perp(g) / abs(g)``, ``g = grad C`` (faithful) or ``grad(C - C0)`` (tuned) |
| :func:`sparsing_pushes`, :func:`sparsing_term` | eq. (4) (spars) | ``-grad_i U``, ``U = Cr exp(-abs(d) / lr)``, zero beyond the cutoff ``R`` |
| :func:`ring_snake_term` | eq. (12) (eqdisc2) | ``alpha/h^2 D2 - beta/h^4 D4`` on the ring |
| :func:`surface_snake_term` | eq. (ELtemp) | ``w10 v_ss + w01 v_rr - 2 w11 v_ssrr - w20 v_ssss - w02 v_rrrr`` on the periodic grid |
| :func:`ring_stability_bound` | Sec. IV, after eq. (eqdisc2) | ``h^4 / (8 beta + 2 alpha h^2)`` |
| :func:`surface_stability_bound` | eq. (ELtemp), forward Euler | ``2 / lambda_max`` of the discrete operator |

Not in the paper (the tuned setting of :mod:`baselines.policies`; each says why):

| function | term |
| --- | --- |
| :func:`goal_newton` | goal with an adaptive gain, ``-k_n (C - C0) g / abs(g)^2`` |
| :func:`saturate` | cap on the goal term's speed |
| :func:`ring_chord_tangent` | the boundary's tangent from the ring neighbours (the paper's information set) |
| :func:`curve_pull` | ``k_c * curve_offset``: the goal on the 3D curve (Sec. V leaves it open) |
| :func:`ring_spacing_term` | slide along the boundary towards the ring neighbours' midpoint |
| :func:`tangential_projection` | remove the part of a force across the boundary |
| :func:`contact_slide` | separate a pair stacked across the boundary |
| :func:`collision_governor` | cap the closing speed so one Euler step keeps a safe gap |
| :func:`goal_priority` | remove the part of the other terms that pushes an agent away from the boundary |
| :func:`neighbour_sphere`, :func:`lag_weight` | the sphere through an agent's grid neighbours, and how far the agent lags inside it |
| :func:`law_stability_bound` | the forward-Euler bound of the internal forces and the goal gains together |

Departures from the paper's literal text (each cited where it is made; see
``/work/shared/PAPER_NOTES.md``): the goal term descends ``P`` (item 1; eqs. (eqxy) and
(eqdisc2) print ``+ grad P``), sparsing repels (item 2; eq. (spars) prints ``+ grad U``), the
tangential term is guarded where the gradient vanishes (item 7), and ``h`` is a free parameter of
the law (item 3).
"""

from __future__ import annotations

import math

import numpy as np

from swarm_env.geometry import perp  # the paper's perp(a, b) = (-b, a), written once in the core

#: Relative tolerance of a gradient: ``g`` is undefined (its terms are zero) where
#: ``abs(g) <= GRADIENT_RTOL * scale``, ``scale`` being the size of the terms ``g`` was computed
#: from (``abs(grad C) + abs(grad C0)`` for ``g = grad C - grad C0``: below that the difference is
#: float32 rounding of the observation). With ``scale = abs(g)`` only ``g = 0`` is undefined. It
#: is relative, not absolute: far from the bumps ``grad C`` is about 2e-7 at R = 8 and still
#: carries the direction to the boundary (PAPER_NOTES items 7 and 12).
GRADIENT_RTOL = 1e-6
#: The smallest positive float: a guard against dividing by an exact zero only.
TINY = float(np.finfo(np.float64).tiny)


def defined(gradient: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Where ``gradient`` ``(..., dim)`` is defined, ``(..., 1)``: ``abs(g) > GRADIENT_RTOL *
    scale`` (``scale`` ``(...)``; None: ``abs(g)`` itself, so only ``g = 0`` is undefined)."""
    norm = np.linalg.norm(gradient, axis=-1, keepdims=True)
    if scale is None:
        return norm > TINY
    return (norm > GRADIENT_RTOL * np.asarray(scale, dtype=np.float64)[..., None]) & (norm > TINY)


def goal_potential(c: np.ndarray, c0: np.ndarray) -> np.ndarray:
    """``P = (C - C0)^2`` (Sec. II), minimal on the target boundary ``C = C0``."""
    return (c - c0) ** 2


def goal_descent(c: np.ndarray, c0: np.ndarray, gradient: np.ndarray, k_p: float) -> np.ndarray:
    """Eq. (1): the goal term ``-k_p grad P`` with ``P = (C - C0)^2``.

    ``grad P = 2 (C - C0) g``. The paper writes ``P = f(C)``, a function of ``C`` alone, so
    ``g = grad C`` (the literal law); the target level ``C0`` of the circle varies in space, and
    ``g = grad(C - C0) = grad C - grad C0`` is the exact gradient of ``(C - C0(x))^2``. The caller
    chooses ``g``.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``c``, ``c0`` | ``(...)`` | concentration and target level at the agent |
    | ``gradient`` | ``(..., dim)`` | ``g``: ``grad C`` or ``grad C - grad C0`` |
    | ``k_p`` | scalar | gain; the paper's literal law has 1 (PAPER_NOTES item 4: about 100 reproduces its figures) |

    Departure: eqs. (eqxy) and (eqdisc2) print ``+ grad P``; descent needs ``-`` (PAPER_NOTES
    item 1, and eq. (1) itself).
    """
    return -k_p * 2.0 * (c - c0)[..., None] * gradient


def goal_newton(
    c: np.ndarray, c0: np.ndarray, gradient: np.ndarray, k_n: float, scale: np.ndarray | None = None,
    difference: np.ndarray | None = None,
) -> np.ndarray:
    """Eq. (1)'s goal term with an adaptive gain (not in the paper): ``-k_n (C - C0) g / abs(g)^2``.

    This is ``-k_p grad P`` with ``k_p = k_n / (2 abs(g)^2)``: a Newton step on ``C - C0 = 0``, so
    ``C - C0`` decays at the same rate ``k_n`` wherever the agent is, instead of crawling where
    the field is flat (on the paper's circle ``abs(grad C)`` ranges from 0.18 to 0.9, so a fixed
    gain is either too weak there or unstable elsewhere; PAPER_NOTES item 4). Forward Euler needs
    ``k_n dt < 2``. Zero where ``g`` is undefined (:func:`defined`, relative to ``scale``).
    ``difference``: ``C - C0`` where it is observed on its own (more precise than ``c - c0``).
    """
    g2 = np.sum(gradient * gradient, axis=-1, keepdims=True)
    safe = defined(gradient, scale)
    diff = (c - c0) if difference is None else difference
    return np.where(safe, -k_n * diff[..., None] * gradient / np.where(safe, g2, 1.0), 0.0)


def tangential_term(direction_gradient: np.ndarray, omega: float, scale: np.ndarray | None = None) -> np.ndarray:
    """Eq. (1): the travel term ``omega perp(g) / abs(g)`` along the level set of ``g``'s function.

    The paper's ``g`` is ``grad C`` (faithful); ``grad(C - C0)`` keeps agents on a target whose
    level ``C0`` varies along it (tuned, PAPER_NOTES item 5). Where ``g`` is undefined
    (:func:`defined`, relative to ``scale``) the term is zero (PAPER_NOTES item 7). 2D only:
    ``perp`` has no 3D meaning.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``direction_gradient`` | ``(..., 2)`` | ``g`` |
    | ``omega`` | scalar | speed along the boundary (paper: 2) |
    """
    norm = np.linalg.norm(direction_gradient, axis=-1, keepdims=True)
    safe = defined(direction_gradient, scale)
    return np.where(safe, omega * perp(direction_gradient) / np.where(safe, norm, 1.0), 0.0)


def sparsing_pushes(
    rel: np.ndarray, mask: np.ndarray, cr: float = 10.0, lr: float = 0.5, cutoff: float = 0.3
) -> np.ndarray:
    """Eq. (4), one push per neighbour: ``-grad_{v_i} U(v_i, v_j)``, ``U = Cr exp(-abs(v_i - v_j) / lr)``.

    The push on agent ``i`` from ``j`` is ``(Cr / lr) exp(-d / lr)`` along ``v_i - v_j`` (away
    from ``j``), for neighbours with ``0 < d < cutoff`` only (the paper's ``R``, not given there);
    zero otherwise. :func:`sparsing_term` is their sum.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``rel`` | ``(..., K, dim)`` | ``v_j - v_i`` for each neighbour slot |
    | ``mask`` | ``(..., K)`` | 1 where the slot holds an agent |
    | ``cr``, ``lr`` | scalars | strength and length scale (paper: 10, 0.5) |
    | ``cutoff`` | scalar | ``R``; PAPER_NOTES item 6: 0.6 wrecks tracking, 0.3 is usable |

    Returns ``(..., K, dim)``.

    Departure: eq. (spars) prints ``+ grad U``, which attracts; sparsing must repel
    (PAPER_NOTES item 2).
    """
    d = np.linalg.norm(rel, axis=-1)
    active = (np.asarray(mask) > 0.5) & (d < cutoff) & (d > 0.0)
    strength = np.where(active, (cr / lr) * np.exp(-d / lr) / np.where(active, d, 1.0), 0.0)
    return -strength[..., None] * rel


def sparsing_term(
    rel: np.ndarray, mask: np.ndarray, cr: float = 10.0, lr: float = 0.5, cutoff: float = 0.3
) -> np.ndarray:
    """Eq. (4): the total repulsion ``sum_j -grad_{v_i} U(v_i, v_j)`` on each agent, ``(..., dim)``
    (see :func:`sparsing_pushes` for the arguments)."""
    return sparsing_pushes(rel, mask, cr, lr, cutoff).sum(axis=-2)


def saturate(vector: np.ndarray, max_norm: float | None) -> np.ndarray:
    """``vector`` scaled down to norm ``max_norm`` where it is longer (unchanged if ``None``).

    Not in the paper: the tuned policies cap the goal term's speed, so that an agent far from the
    boundary does not jump across it in one Euler step (with ``k_p = 100`` the descent of eq. (1)
    commands speeds above 100 at the swarm's start).
    """
    if max_norm is None:
        return vector
    norm = np.linalg.norm(vector, axis=-1, keepdims=True)
    return vector * np.minimum(1.0, max_norm / np.maximum(norm, 1e-300))  # only guards a zero norm


def tangential_projection(vector: np.ndarray, normal: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """``vector`` with its component along ``normal`` removed: ``v - (v . n) n / abs(n)^2``.

    Not in the paper. The tuned policies project the sparsing push on the boundary's tangent
    space (``normal = grad(C - C0)``) so that it spreads agents along the boundary instead of
    pushing them off it (PAPER_NOTES item 6: the full push at ``Cr = 10`` dominates the goal
    term). Where ``normal`` is undefined (:func:`defined`, relative to ``scale``) the vector is
    returned unchanged.
    """
    n2 = np.sum(normal * normal, axis=-1, keepdims=True)
    safe = defined(normal, scale)
    along = np.sum(vector * normal, axis=-1, keepdims=True) / np.where(safe, n2, 1.0)
    return np.where(safe, vector - along * normal, vector)


def contact_slide(pushes: np.ndarray, rel: np.ndarray, normal: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """A tie-breaker for two agents stacked across the boundary (not in the paper).

    A push projected on the boundary cannot separate two agents one behind the other along the
    normal, and the full push only holds them off the boundary, both at the same error, for
    ever. This term adds to each push its own length along the tangent: forward when the
    neighbour lies on the ``normal`` side, backward otherwise, so the pair slides apart along the
    boundary (each agent decides from its own observation; the two decisions are opposite).

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``pushes`` | ``(..., K, dim)`` | the sparsing pushes (:func:`sparsing_pushes`) |
    | ``rel`` | ``(..., K, dim)`` | neighbour positions relative to the agent |
    | ``normal`` | ``(..., dim)`` | ``grad(C - C0)``, pointing to the side where ``C > C0`` |
    | ``tangent`` | ``(..., dim)`` | unit tangent of the boundary |
    """
    side = np.sign(np.sum(rel * normal[..., None, :], axis=-1, keepdims=True))
    return np.linalg.norm(pushes, axis=-1, keepdims=True) * side * tangent[..., None, :]


def collision_governor(
    velocity: np.ndarray, rel: np.ndarray, mask: np.ndarray, dt: float, safe_distance: float
) -> np.ndarray:
    """Limit the speed towards each neighbour so that one Euler step cannot close a gap below
    ``safe_distance`` (not in the paper; a decentralised safety layer over sparsing).

    For each neighbour ``j`` (nearest first) with unit direction ``u = rel / abs(rel)``, the closing
    speed ``v . u`` is cut to ``max(0, (abs(rel) - safe_distance) / (2 dt))``: if both agents of a
    pair obey it, the pair's distance after the step is at least ``safe_distance`` (to first
    order; motion across ``u`` only adds distance). The components away from and across the
    neighbour are untouched, so an agent is never stopped, only kept from closing in.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``velocity`` | ``(..., dim)`` | the commanded velocity |
    | ``rel``, ``mask`` | ``(..., K, dim)``, ``(..., K)`` | proximity neighbours |
    | ``dt`` | scalar | the env's time step |
    | ``safe_distance`` | scalar | the gap to keep (at least the env's ``min_distance``) |
    """
    v = np.array(velocity, dtype=np.float64, copy=True)
    d = np.linalg.norm(rel, axis=-1)
    live = (np.asarray(mask) > 0.5) & (d > 0.0)
    for k in range(rel.shape[-2]):
        u = np.where(live[..., k, None], rel[..., k, :] / np.where(live[..., k], d[..., k], 1.0)[..., None], 0.0)
        closing = np.sum(v * u, axis=-1)
        allowed = np.maximum(0.0, (d[..., k] - safe_distance) / (2.0 * dt))
        excess = np.where(live[..., k], np.maximum(0.0, closing - allowed), 0.0)
        v = v - excess[..., None] * u
    return v


def goal_priority(force: np.ndarray, goal: np.ndarray, weight: np.ndarray) -> np.ndarray:
    """``force`` without the part that opposes the goal term (not in the paper).

    With ``u = goal / abs(goal)`` the unit direction in which the goal term moves the agent, the
    component ``min(0, force . u)`` (the push back, away from the boundary) is removed, scaled by
    ``weight``; the rest of ``force`` (along ``u`` towards the boundary, and across it) is kept.
    Where the goal term is zero (on the boundary) ``force`` is unchanged.

    Why: on the paper's information set an agent that lags inside the circle is held there when
    the ring's pull and its neighbours' sparsing push add up to the capped goal term (measured on
    ``paper_2d_time_varying``, A0 = 0.15, seed 0: an agent sat 12-15% off from t = 0.9 to 1.06
    with goal (-6.7, -4.9), ring (1.1, 5.9) and sparsing (5.1, 0.2)). With the push back removed
    the goal always wins the direction across the boundary; the internal forces and sparsing still
    order and space the swarm along it.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``force`` | ``(..., dim)`` | the sum of the other terms (internal forces, sparsing) |
    | ``goal`` | ``(..., dim)`` | the goal term (its direction only is used) |
    | ``weight`` | ``(..., 1)`` | 0 (``force`` unchanged) to 1 (the whole push back removed) |
    """
    norm = np.linalg.norm(goal, axis=-1, keepdims=True)
    ok = norm > TINY
    u = np.where(ok, goal / np.where(ok, norm, 1.0), 0.0)
    against = np.minimum(0.0, np.sum(force * u, axis=-1, keepdims=True))
    return force - weight * against * u


def neighbour_sphere(link_rel: np.ndarray, link_mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The least-squares sphere through an agent's live links (not in the paper): its centre
    relative to the agent ``(..., 3)`` and its radius ``(...)``.

    Each live link ``p`` (relative to the agent) gives ``2 p . c + k = abs(p)^2`` in the unknowns
    ``c`` (the centre) and ``k = rho^2 - abs(c)^2``; the normal equations of the ``(K, 4)`` system
    are solved per agent. Fewer than 4 live links in general position leave the fit undefined:
    the radius is then 0 (see :func:`lag_weight`).

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``link_rel`` | ``(..., K, 3)`` | neighbour positions relative to the agent |
    | ``link_mask`` | ``(..., K)`` | 1 where the link is live |
    """
    live = (np.asarray(link_mask) > 0.5)[..., None].astype(np.float64)
    a = np.concatenate([2.0 * link_rel, np.ones(link_rel.shape[:-1] + (1,))], axis=-1) * live
    b = np.sum(link_rel * link_rel, axis=-1, keepdims=True) * live
    ata = np.einsum("...ki,...kj->...ij", a, a)
    atb = np.einsum("...ki,...kj->...ij", a, b)[..., 0]
    # a relative ridge keeps a degenerate fit (coplanar or missing links) solvable; it is 1e-12
    # of the system's own scale, far below the rounding of any well-posed fit
    ridge = 1e-12 * np.maximum(np.trace(ata, axis1=-2, axis2=-1), TINY)[..., None, None] * np.eye(4)
    solution = np.linalg.solve(ata + ridge, atb[..., None])[..., 0]
    centre, k = solution[..., :3], solution[..., 3]
    radius = np.sqrt(np.maximum(k + np.sum(centre * centre, axis=-1), 0.0))
    return centre, radius


def lag_weight(centre: np.ndarray, radius: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """How far an agent lags inside the sphere through its neighbours (not in the paper), as the
    weight of its escape ``(..., 1)`` and the outward direction ``(..., 3)``.

    The lag is ``(rho - abs(c)) / rho``: 0 when the agent lies on its neighbours' sphere (any
    agent of a swarm spread over a sphere), positive inside it. The weight rises linearly from 0
    at ``lag = threshold`` to 1 at ``2 threshold``; the direction is ``-c / abs(c)``, away from
    the fitted centre. Where the fit is undefined (radius 0) the weight is 0.
    """
    distance = np.linalg.norm(centre, axis=-1)
    ok = (radius > TINY) & (distance > TINY)
    lag = np.where(ok, (radius - distance) / np.where(ok, radius, 1.0), 0.0)
    weight = np.clip((lag - threshold) / threshold, 0.0, 1.0)[..., None]
    outward = np.where(ok[..., None], -centre / np.where(ok, distance, 1.0)[..., None], 0.0)
    return weight, outward


def second_difference(minus: np.ndarray, plus: np.ndarray) -> np.ndarray:
    """``x_{i+1} - 2 x_i + x_{i-1} = r_{+1} + r_{-1}`` from relative positions ``r_k = x_{i+k} - x_i``."""
    return plus + minus


def fourth_difference(minus2: np.ndarray, minus: np.ndarray, plus: np.ndarray, plus2: np.ndarray) -> np.ndarray:
    """``x_{i-2} - 4 x_{i-1} + 6 x_i - 4 x_{i+1} + x_{i+2} = r_{-2} - 4 r_{-1} - 4 r_{+1} + r_{+2}``."""
    return minus2 - 4.0 * minus - 4.0 * plus + plus2


def ring_snake_term(link_rel: np.ndarray, alpha: float = 0.01, beta: float = 1e-4, h: float = 0.1) -> np.ndarray:
    """Eq. (12) (eqdisc2): the ring's internal force ``alpha/h^2 D2 x_i - beta/h^4 D4 x_i``.

    ``D2`` and ``D4`` are the periodic second and fourth differences along the ring, computed
    from the relative positions of the links ``i-2, i-1, i+1, i+2`` (a dead link's slot is zero,
    as the observation leaves it).

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``link_rel`` | ``(..., 4, dim)`` | ``x_j - x_i`` for ``j = i-2, i-1, i+1, i+2`` |
    | ``alpha``, ``beta`` | scalars | elasticity and rigidity (paper: 0.01, 1e-4) |
    | ``h`` | scalar | the spacing of the discretisation (PAPER_NOTES item 3: not ``1/N``) |
    """
    m2, m1, p1, p2 = (link_rel[..., k, :] for k in range(4))
    return (alpha / h**2) * second_difference(m1, p1) - (beta / h**4) * fourth_difference(m2, m1, p1, p2)


def surface_snake_term(
    link_rel: np.ndarray,
    w10: float = 0.01,
    w01: float = 0.01,
    w11: float = 1e-4,
    w20: float = 1e-4,
    w02: float = 1e-4,
    h_s: float = 1.0,
    h_r: float = 0.2,
) -> np.ndarray:
    """Eq. (ELtemp): the surface's internal force on the periodic grid.

    ``dv/dt = w10 v_ss + w01 v_rr - 2 w11 v_ssrr - w20 v_ssss - w02 v_rrrr - grad P``. Each sign
    follows from the energy (eq. (energy)) by integrating its first variation by parts: the
    first-derivative terms give ``-v_ss`` (so ``+`` in the flow), the second-derivative terms
    ``+v_ssss`` and ``+v_ssrr`` (so ``-``); the paper's eq. (ELtemp) has the same signs once its
    left-hand side is moved over. Finite differences with spacings ``h_s``, ``h_r``:
    ``v_ssrr ~ sum(diagonals) - 2 (r_{s-1} + r_{s+1} + r_{r-1} + r_{r+1})`` over ``h_s^2 h_r^2``
    (the ``+4 v`` term vanishes in relative positions).

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``link_rel`` | ``(..., 12, dim)`` | grid links: ``s-2, s-1, s+1, s+2``, ``r-2, r-1, r+1, r+2``, diagonals ``(s+1, r+1), (s+1, r-1), (s-1, r+1), (s-1, r-1)`` |
    | ``w10``, ``w01`` | scalars | elasticity along ``s``, ``r`` |
    | ``w11`` | scalar | resistance to twist |
    | ``w20``, ``w02`` | scalars | rigidity along ``s``, ``r`` |
    | ``h_s``, ``h_r`` | scalars | grid spacings |

    The paper gives no values for the ``w``; the defaults reuse the ring's ``alpha`` and ``beta``.
    """
    s_m2, s_m1, s_p1, s_p2 = (link_rel[..., k, :] for k in range(4))
    r_m2, r_m1, r_p1, r_p2 = (link_rel[..., k, :] for k in range(4, 8))
    diagonals = link_rel[..., 8:12, :].sum(axis=-2)
    v_ss = second_difference(s_m1, s_p1) / h_s**2
    v_rr = second_difference(r_m1, r_p1) / h_r**2
    v_ssrr = (diagonals - 2.0 * (s_m1 + s_p1 + r_m1 + r_p1)) / (h_s**2 * h_r**2)
    v_ssss = fourth_difference(s_m2, s_m1, s_p1, s_p2) / h_s**4
    v_rrrr = fourth_difference(r_m2, r_m1, r_p1, r_p2) / h_r**4
    return w10 * v_ss + w01 * v_rr - 2.0 * w11 * v_ssrr - w20 * v_ssss - w02 * v_rrrr


def ring_spacing_term(link_rel: np.ndarray, tangent: np.ndarray, k_s: float) -> np.ndarray:
    """``k_s (T . (r_{-1} + r_{+1}) / 2) T``: slide along the boundary towards the midpoint of the
    ring neighbours ``i-1``, ``i+1`` (not in the paper).

    This is the tangential half of the ring's second difference with its own gain: it spreads the
    swarm evenly along the boundary without the inward pull of the full elastic term (which, at a
    gain large enough to spread the swarm, biases agents inside a convex boundary).

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``link_rel`` | ``(..., 4, dim)`` | ring links ``i-2, i-1, i+1, i+2`` |
    | ``tangent`` | ``(..., dim)`` | unit tangent of the boundary (zero where undefined) |
    | ``k_s`` | scalar | rate; forward Euler needs ``k_s dt < 2`` |
    """
    midpoint = 0.5 * (link_rel[..., 1, :] + link_rel[..., 2, :])
    return k_s * np.sum(midpoint * tangent, axis=-1, keepdims=True) * tangent


def ring_chord_tangent(link_rel: np.ndarray, link_mask: np.ndarray) -> np.ndarray:
    """The unit tangent of the ring at an agent from its ring links: ``(r_{+1} - r_{-1}) /
    abs(r_{+1} - r_{-1})``, pointing to the next agent (not in the paper).

    On the paper's information set (``observe="paper"``, no ``grad_C0``) an agent cannot compute
    the direction of a boundary whose level ``C0`` varies along it, but its ring neighbours lie
    on that boundary too: the chord through them is parallel to the boundary's tangent (exactly,
    on a circle with evenly spaced neighbours). Zero where either link is dead.

    | argument | shape | meaning |
    | --- | --- | --- |
    | ``link_rel`` | ``(..., 4, dim)`` | ring links ``i-2, i-1, i+1, i+2`` |
    | ``link_mask`` | ``(..., 4)`` | 1 where the link is live |
    """
    chord = link_rel[..., 2, :] - link_rel[..., 1, :]
    live = (np.asarray(link_mask)[..., 1:3] > 0.5).all(axis=-1, keepdims=True)
    norm = np.linalg.norm(chord, axis=-1, keepdims=True)
    ok = live & (norm > TINY)
    return np.where(ok, chord / np.where(ok, norm, 1.0), 0.0)


def curve_pull(curve_offset: np.ndarray, k_c: float) -> np.ndarray:
    """The goal term for a curve in 3D: ``k_c * curve_offset`` (not in the paper).

    On the curve of eq. (exquisite) the paper evaluates ``C0`` on the curve, but ``P`` is then
    minimal on a whole surface through the curve (PAPER_NOTES), so ``-grad P`` alone does
    not hold an agent on the curve. This term pulls the agent straight at its nearest curve point
    (``curve_offset`` = nearest point - agent) with rate ``k_c`` (forward Euler needs
    ``k_c dt < 2``).
    """
    return k_c * curve_offset


def ring_stability_bound(alpha: float, beta: float, h: float) -> float:
    """The forward-Euler bound of the ring snake (Sec. IV, from Marthaler & Bertozzi):
    ``dt < h^4 / (8 beta + 2 alpha h^2)`` (infinite without internal forces)."""
    denominator = 8.0 * beta + 2.0 * alpha * h**2
    return float("inf") if denominator == 0 else h**4 / denominator


def surface_stability_bound(
    w10: float, w01: float, w11: float, w20: float, w02: float, h_s: float, h_r: float
) -> float:
    """The forward-Euler bound of eq. (ELtemp)'s internal terms: ``dt < 2 / lambda_max``.

    ``lambda_max = 4 w10/h_s^2 + 4 w01/h_r^2 + 32 w11/(h_s^2 h_r^2) + 16 w20/h_s^4 + 16 w02/h_r^4``
    is the largest eigenvalue of the discrete operator (the checkerboard mode). With one direction
    only (``w01 = w11 = w02 = 0``) it is the ring's bound ``h^4 / (8 beta + 2 alpha h^2)``.
    """
    lam = (
        4.0 * w10 / h_s**2
        + 4.0 * w01 / h_r**2
        + 32.0 * w11 / (h_s**2 * h_r**2)
        + 16.0 * w20 / h_s**4
        + 16.0 * w02 / h_r**4
    )
    return float("inf") if lam == 0 else 2.0 / lam


def law_stability_bound(internal_bound: float, *rates: float) -> float:
    """The forward-Euler bound of a whole law (not in the paper): ``dt < 2 / (2 / internal_bound
    + sum(rates))``.

    ``internal_bound`` is the bound of the internal forces alone (:func:`ring_stability_bound`,
    :func:`surface_stability_bound`), whose largest decay rate is ``2 / internal_bound``; ``rates``
    are the decay rates of the linear goal terms, ``k_n`` of :func:`goal_newton` and ``k_c`` of
    :func:`curve_pull`. The largest rate of a sum of such terms is at most the sum of their largest
    rates, so this bound is sufficient (it is exact when the slowest directions coincide). The
    descent goal of :func:`goal_descent` has the rate ``2 k_p abs(g)^2``, which depends on the
    field, and is not included.
    """
    total = (0.0 if math.isinf(internal_bound) else 2.0 / internal_bound) + sum(rates)
    return float("inf") if total == 0 else 2.0 / total
