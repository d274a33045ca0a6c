"""Tests of the paper's laws as policies (baselines.laws, baselines.policies).

| test | checks |
| --- | --- |
| decentralisation (ring, surface) | each agent's action from its own observation equals the law computed from the global positions and the ring/grid indices |
| stability | a dt at or above the forward-Euler bound raises, naming the bound |
| targets | shortened runs of the tuned laws meet issue 3's targets |
| every scenario | faithful and tuned run on every scenario without NaN |
| make_policy | the names, the class each builds, the unknown-name error, the dict interface |
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import swarm_env
from baselines import (
    POLICY_NAMES,
    GradientTangentPolicy,
    LawConstants,
    RandomPolicy,
    SnakePolicy,
    SurfaceSnakePolicy,
    laws,
    make_policy,
)
from swarm_env.scenarios import list_scenarios, make_config
from swarm_env.world import World


def _world(scenario: str, **overrides) -> World:
    world = World(make_config(scenario, **overrides), num_envs=1)
    world.reset(seed=0)
    return world


def _run(world: World, policy, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Step ``world`` with ``policy``; return times ``(T,)`` and relative errors ``(T, N)``."""
    times, errors = [], []
    for _ in range(steps):
        world.step(policy.act_batch(world.observe()))
        times.append(world.t[0])
        errors.append(world.sensing.relative_error[0].copy())
    return np.asarray(times), np.asarray(errors)


def _f32(x: np.ndarray) -> np.ndarray:
    """The observation's float32 rounding of a sensed quantity."""
    return np.asarray(x, dtype=np.float32).astype(np.float64)


def _global_law(world: World, pol, internal: np.ndarray, links: np.ndarray | None = None) -> np.ndarray:
    """The policy's law recomputed from the world's global state, ``(N, dim)``.

    Nothing here reads the observation vector: the field, the target, the positions and the
    given ``internal`` force (computed by the caller from ring or grid indices) are the inputs.
    Each sensed quantity is rounded to float32, as the agents' sensors report it. ``links``
    ``(N, K, dim)``: the offsets of each agent's grid links (from grid indices), for the surface
    snake's escape from a dimple (a sphere fitted by ``np.linalg.lstsq``).
    """
    x = world.positions[0]
    n, dim = x.shape
    cfg = world.config
    c, grad_c = world.field.evaluate(world.positions, world.t)
    sample = world.target.evaluate(world.field, world.positions, world.t)
    c, grad_c = _f32(c[0]), _f32(grad_c[0])
    c0, grad_c0 = _f32(sample.level[0]), _f32(sample.level_grad[0])
    normal = grad_c - grad_c0  # grad(C - C0)

    def unit_perp(v: np.ndarray) -> np.ndarray:
        return np.stack([-v[:, 1], v[:, 0]], axis=1) / np.linalg.norm(v, axis=1, keepdims=True)

    tangent = unit_perp(grad_c if pol.constants.tangent == "C" else normal) if dim == 2 else np.zeros_like(x)

    def fade(force: np.ndarray) -> np.ndarray:
        if not pol.constants.band:
            return force
        along = (
            force
            - np.sum(force * normal, axis=1, keepdims=True) / np.sum(normal * normal, axis=1, keepdims=True) * normal
        )
        estimate = np.abs(c - c0) / np.linalg.norm(normal, axis=1)
        weight = np.clip(estimate / pol.constants.band, 0.0, 1.0)[:, None]
        return along + weight * (force - along)

    g = grad_c if pol.constants.goal_gradient == "C" else normal
    if pol.constants.k_n:
        goal = -pol.constants.k_n * (c - c0)[:, None] * g / np.sum(g * g, axis=1, keepdims=True)
    else:
        goal = -pol.constants.k_p * 2 * (c - c0)[:, None] * g
    if pol.constants.goal_speed is not None:
        norm = np.maximum(np.linalg.norm(goal, axis=1, keepdims=True), 1e-300)  # a zero goal (on a root) stays zero
        goal = goal * np.minimum(1.0, pol.constants.goal_speed / norm)
    if links is not None and getattr(pol, "k_out", 0.0):
        for i in range(n):  # |p - c|^2 = rho^2 for each link p: 2 p.c + (rho^2 - |c|^2) = |p|^2
            a = np.concatenate([2 * links[i], np.ones((len(links[i]), 1))], axis=1)
            (cx, cy, cz, k), *_ = np.linalg.lstsq(a, np.sum(links[i] ** 2, axis=1), rcond=None)
            centre = np.array([cx, cy, cz])
            rho = np.sqrt(k + centre @ centre)
            lag = (rho - np.linalg.norm(centre)) / rho
            w = np.clip((lag - pol.lag_threshold) / pol.lag_threshold, 0.0, 1.0)
            goal[i] = (1 - w) * goal[i] - w * pol.k_out * centre / np.linalg.norm(centre)

    # the k nearest agents within the sensing radius, nearest first, from all-pairs distances
    neighbours, offsets = [], []
    for i in range(n):
        d = np.linalg.norm(x - x[i], axis=1)
        d[i] = np.inf
        order = [j for j in np.argsort(d, kind="stable")[: cfg.proximity_k] if d[j] <= cfg.sensing_radius]
        neighbours.append(order)
        offsets.append([_f32(x[j] - x[i]) for j in order])

    sparsing = np.zeros_like(x)
    far = np.zeros_like(x)
    for i in range(n):
        for rel in offsets[i]:
            dist = np.linalg.norm(rel)
            if dist >= pol.constants.cutoff:
                continue
            push = -(pol.constants.cr / pol.constants.lr) * np.exp(-dist / pol.constants.lr) * rel / dist
            if pol.constants.sparsing_mode == "full":
                sparsing[i] += push
            elif dist < pol.constants.contact_radius:
                slide = np.linalg.norm(push) * np.sign(rel @ normal[i]) * tangent[i] if dim == 2 else 0.0
                sparsing[i] += push + slide
            else:
                far[i] += push
    sparsing = sparsing + fade(far)
    velocity = internal + goal + pol.constants.omega * tangent + sparsing
    if pol.constants.max_speed is not None:
        speed = np.linalg.norm(velocity, axis=1, keepdims=True)
        velocity = velocity * np.minimum(1.0, pol.constants.max_speed / speed)
    if pol.constants.safe_distance:
        for i in range(n):
            for rel in offsets[i]:
                dist = np.linalg.norm(rel)
                u = rel / dist
                excess = max(0.0, velocity[i] @ u - max(0.0, (dist - pol.constants.safe_distance) / (2 * cfg.dt)))
                velocity[i] = velocity[i] - excess * u
    return velocity


def _ring_internal(world: World, pol) -> np.ndarray:
    """Eq. (eqdisc2)'s internal force (and the tuned spacing term) from ring indices ``i +- 1, 2``."""
    x = world.positions[0]
    r = {k: _f32(np.roll(x, -k, axis=0) - x) for k in (-2, -1, 1, 2)}  # x_{i+k} - x_i, as sensed
    d2 = (x + r[1]) - 2 * x + (x + r[-1])
    d4 = (x + r[-2]) - 4 * (x + r[-1]) + 6 * x - 4 * (x + r[1]) + (x + r[2])
    force = pol.alpha / pol.h**2 * d2 - pol.beta / pol.h**4 * d4
    if pol.k_s:
        _, grad_c = world.field.evaluate(world.positions, world.t)
        sample = world.target.evaluate(world.field, world.positions, world.t)
        normal = _f32(grad_c[0]) - _f32(sample.level_grad[0])
        t = np.stack([-normal[:, 1], normal[:, 0]], axis=1) / np.linalg.norm(normal, axis=1, keepdims=True)
        force = force + pol.k_s * np.sum(0.5 * (r[1] + r[-1]) * t, axis=1, keepdims=True) * t
    return force


def _fade_internal(world: World, pol, force: np.ndarray) -> np.ndarray:
    """The tuned fade of the internal force across the boundary (see ``_global_law``)."""
    if not pol.constants.band:
        return force
    c, grad_c = world.field.evaluate(world.positions, world.t)
    sample = world.target.evaluate(world.field, world.positions, world.t)
    normal = _f32(grad_c[0]) - _f32(sample.level_grad[0])
    diff = _f32(c[0]) - _f32(sample.level[0])
    along = (
        force - np.sum(force * normal, axis=1, keepdims=True) / np.sum(normal * normal, axis=1, keepdims=True) * normal
    )
    weight = np.clip(np.abs(diff) / np.linalg.norm(normal, axis=1) / pol.constants.band, 0.0, 1.0)[:, None]
    return along + weight * (force - along)


@pytest.mark.parametrize("name", ["snake", "snake-faithful"])
def test_ring_policy_is_decentralised(name: str) -> None:
    """Each agent's ring action from its own observation == eq. (eqdisc2) from global positions."""
    world = _world("paper_2d_swarm")
    pol = make_policy(name, world)
    _run(world, pol, 25)  # a generic, non-symmetric state with close neighbours
    action = pol.act_batch(world.observe())[0]
    internal = _fade_internal(world, pol, _ring_internal(world, pol))
    expected = _global_law(world, pol, internal)
    assert np.abs(expected).max() > 1.0  # a non-trivial state
    np.testing.assert_allclose(action, expected, atol=1e-6, rtol=0)


def test_ring_policy_is_decentralised_with_close_pairs() -> None:
    """The same at a jittered start, where the contact push, the slide, the speed cap and the
    governor all act (checked: switching each off changes the actions)."""
    world = _world("paper_2d_swarm", start_jitter=0.03)
    pol = make_policy("snake", world)
    obs = world.observe()
    action = pol.act_batch(obs)[0]
    for constant, off in (("safe_distance", 0.0), ("max_speed", 1e9), ("contact_radius", 0.0)):
        assert np.abs(make_policy("snake", world, **{constant: off}).act_batch(obs)[0] - action).max() > 1e-3
    expected = _global_law(world, pol, _fade_internal(world, pol, _ring_internal(world, pol)))
    np.testing.assert_allclose(action, expected, atol=1e-6, rtol=0)


@pytest.mark.parametrize("name", ["gradient-tangent", "gradient-tangent-faithful"])
def test_gradient_tangent_sparsing_is_decentralised(name: str) -> None:
    """Eq. (1) + eq. (4) on four agents started 0.05 apart: own observation == global law."""
    world = _world("paper_2d_sparsing")
    pol = make_policy(name, world, sparsing=True)
    action = pol.act_batch(world.observe())[0]
    expected = _global_law(world, pol, np.zeros_like(world.positions[0]))
    np.testing.assert_allclose(action, expected, atol=1e-6, rtol=0)


@pytest.mark.parametrize("name", ["snake", "snake-faithful"])
def test_surface_policy_is_decentralised(name: str) -> None:
    """Each agent's surface action from its own observation == eq. (ELtemp) on the global grid."""
    world = _world("paper_3d_surface")
    pol = make_policy(name, world)
    assert isinstance(pol, SurfaceSnakePolicy)
    _run(world, pol, 15)
    obs = world.observe()
    action = pol.act_batch(obs)[0]
    if name == "snake":  # the escape from a dimple acts in this state (5 agents lag > 3%)
        assert np.abs(make_policy(name, world, k_out=0.0).act_batch(obs)[0] - action).max() > 1e-3

    ns, nr = world.config.grid_shape
    v = world.positions[0].reshape(ns, nr, 3)

    def sh(ds: int, dr: int) -> np.ndarray:  # v[s + ds, r + dr], periodic, offset rounded as sensed
        return v + _f32(np.roll(np.roll(v, -ds, axis=0), -dr, axis=1) - v)

    v_ss = (sh(1, 0) - 2 * v + sh(-1, 0)) / pol.h_s**2
    v_rr = (sh(0, 1) - 2 * v + sh(0, -1)) / pol.h_r**2
    v_ssrr = (
        sh(1, 1)
        - 2 * sh(1, 0)
        + sh(1, -1)
        - 2 * (sh(0, 1) - 2 * v + sh(0, -1))
        + sh(-1, 1)
        - 2 * sh(-1, 0)
        + sh(-1, -1)
    ) / (pol.h_s**2 * pol.h_r**2)
    v_ssss = (sh(-2, 0) - 4 * sh(-1, 0) + 6 * v - 4 * sh(1, 0) + sh(2, 0)) / pol.h_s**4
    v_rrrr = (sh(0, -2) - 4 * sh(0, -1) + 6 * v - 4 * sh(0, 1) + sh(0, 2)) / pol.h_r**4
    w = pol.weights
    internal = w["w10"] * v_ss + w["w01"] * v_rr - 2 * w["w11"] * v_ssrr - w["w20"] * v_ssss - w["w02"] * v_rrrr
    shifts = [(-2, 0), (-1, 0), (1, 0), (2, 0), (0, -2), (0, -1), (0, 1), (0, 2), (1, 1), (1, -1), (-1, 1), (-1, -1)]
    links = np.stack([(sh(ds, dr) - v).reshape(-1, 3) for ds, dr in shifts], axis=1)
    expected = _global_law(world, pol, _fade_internal(world, pol, internal.reshape(-1, 3)), links)
    np.testing.assert_allclose(action, expected, atol=1e-6, rtol=0)


def test_curve_policy_uses_offset_and_tangent() -> None:
    world = _world("paper_3d_curve")
    pol = make_policy("snake", world, sparsing=False, alpha=0.0, beta=0.0, k_p=0.0, k_n=0.0)
    obs = world.observe()[0]
    sample = world.target.evaluate(world.field, world.positions, world.t)
    expected = pol.constants.k_c * (sample.nearest[0] - world.positions[0]) + pol.constants.omega * sample.tangent[0]
    np.testing.assert_allclose(pol.act_batch(obs), expected, atol=1e-5)


# ------------------------------------------------------------------------------------ stability
def test_ring_stability_bound_raises() -> None:
    world = _world("paper_2d_swarm")
    bound = laws.ring_stability_bound(0.01, 1e-4, 0.05)
    assert bound == pytest.approx(0.05**4 / (8e-4 + 2 * 0.01 * 0.05**2))
    assert bound < world.config.dt
    with pytest.raises(ValueError, match=r"stability bound.*h\^4 / \(8 beta \+ 2 alpha h\^2\)"):
        make_policy("snake", world, h=0.05)
    with pytest.raises(ValueError, match=f"{bound:.6g}"):
        SnakePolicy(world.layout, 2, h=0.05, dt=bound)
    SnakePolicy(world.layout, 2, h=0.05, k_n=0, dt=0.99 * bound)  # just below (no goal gain): fine
    with pytest.raises(ValueError, match="stability bound"):
        make_policy("snake", world, h=1.0 / 25)  # PAPER_NOTES item 3: h = 1/N is unstable


def test_whole_law_stability_bound_counts_the_goal_gains() -> None:
    """Below the internal forces' bound, the goal's k_n (and the curve pull k_c) can still make
    forward Euler unstable: the whole law's bound 2 / (2 / internal + k_n + k_c) is checked."""
    assert laws.law_stability_bound(float("inf"), 40.0) == pytest.approx(2 / 40)
    assert laws.law_stability_bound(0.1, 40.0, 50.0) == pytest.approx(2 / (20 + 90))
    assert laws.law_stability_bound(float("inf")) == float("inf")
    single = _world("paper_2d_single")
    make_policy("gradient-tangent", single, dt=0.049)  # k_n = 40: just below 2 / 40
    with pytest.raises(ValueError, match="whole law.*k_n = 40"):
        make_policy("gradient-tangent", single, dt=0.05)
    ring = _world("paper_2d_swarm")
    with pytest.raises(ValueError, match="whole law"):  # internal bound 0.1, whole law 2 / 60
        make_policy("snake", ring, dt=0.05)
    curve = _world("paper_3d_curve")
    pol = make_policy("snake", curve)
    assert pol.stability_bound == pytest.approx(2 / (2 / pol.internal_bound + 40 + 50))
    with pytest.raises(ValueError, match="k_c = 50"):
        make_policy("snake", curve, dt=0.03)
    # the bound itself, up to rounding, is refused (h = 0.1 gives 0.10000000000000002)
    with pytest.raises(ValueError, match="ring snake"):
        SnakePolicy(ring.layout, 2, k_n=0, dt=0.1)


@pytest.mark.parametrize(
    "name, constants",
    [
        ("snake", {"h": float("nan")}),
        ("snake", {"alpha": float("nan")}),
        ("snake", {"dt": float("nan")}),
        ("snake", {"dt": -1.0}),
        ("snake", {"max_speed": float("nan")}),
        ("snake", {"k_n": -1.0}),
        ("gradient-tangent", {"omega": float("inf")}),
        ("gradient-tangent", {"cutoff": 0.0}),
        ("random", {"seed": -1}),
    ],
)
def test_constants_that_are_not_finite_numbers_are_refused(name, constants) -> None:
    world = _world("paper_2d_swarm" if name == "snake" else "paper_2d_sparsing")
    key = next(iter(constants))
    with pytest.raises(ValueError, match=key):
        make_policy(name, world, **constants)


def test_dict_form_names_the_agent_with_a_bad_observation() -> None:
    world = _world("paper_2d_swarm")
    pol = make_policy("snake", world)
    obs = world.observe()[0]
    good = {f"agent_{i}": obs[i] for i in range(len(obs))}
    assert set(pol(good)) == set(good)
    ragged = dict(good, agent_3=obs[3][:-1])
    with pytest.raises(ValueError, match="agent 'agent_3' has shape"):
        pol(ragged)
    with pytest.raises(ValueError, match="agent 'agent_0' has shape \\(\\)"):
        pol(dict(good, agent_0=1.0))
    with pytest.raises(TypeError, match="must be a dict"):
        pol(list(good.values()))


def test_surface_stability_bound_raises() -> None:
    world = _world("paper_3d_surface")
    # one direction only: the surface bound is the ring's
    assert laws.surface_stability_bound(0.01, 0, 0, 1e-4, 0, 0.1, 1.0) == pytest.approx(
        laws.ring_stability_bound(0.01, 1e-4, 0.1)
    )
    with pytest.raises(ValueError, match="stability bound of the surface snake"):
        make_policy("surface-snake", world, h_r=0.02)


def test_unstable_h_actually_diverges() -> None:
    """The bound is not decorative: below it the ring law is stable, above it it blows up."""
    n = 25
    angle = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(angle), np.sin(angle)], axis=1) + 1e-3 * np.random.default_rng(0).normal(size=(n, 2))

    def spread(h: float) -> float:
        x = ring.copy()
        for _ in range(200):
            rel = np.stack([np.roll(x, -k, axis=0) - x for k in (-2, -1, 1, 2)], axis=1)
            x = x + 0.01 * laws.ring_snake_term(rel, 0.01, 1e-4, h)
        return float(np.abs(x).max())

    assert spread(0.1) < 2.0
    assert spread(0.05) > 10.0


# ------------------------------------------------------------------------------------ laws
def test_sparsing_repels_within_cutoff_only() -> None:
    rel = np.array([[[0.1, 0.0], [0.0, 0.5]]])
    mask = np.array([[1.0, 1.0]])
    push = laws.sparsing_term(rel, mask, cr=10, lr=0.5, cutoff=0.3)
    assert push[0, 0] == pytest.approx(-(10 / 0.5) * np.exp(-0.1 / 0.5))  # away from the neighbour
    assert push[0, 1] == 0.0  # the neighbour at 0.5 is beyond R
    assert np.all(laws.sparsing_term(rel, np.zeros((1, 2)), cutoff=1.0) == 0.0)


def test_collision_governor_keeps_the_gap() -> None:
    """Two agents flying at each other: after one governed Euler step they are still apart."""
    dt, safe = 0.01, 0.06
    x = np.array([[0.0, 0.0], [0.08, 0.0]])
    v = np.array([[10.0, 3.0], [-10.0, 0.0]])
    rel = np.stack([x[1] - x[0], x[0] - x[1]])[:, None, :]
    governed = laws.collision_governor(v, rel, np.ones((2, 1)), dt, safe)
    assert np.linalg.norm((x[1] + dt * governed[1]) - (x[0] + dt * governed[0])) >= safe - 1e-12
    assert governed[0, 1] == pytest.approx(3.0)  # the motion across the pair is untouched
    far = laws.collision_governor(v, 10 * rel, np.ones((2, 1)), dt, safe)
    np.testing.assert_array_equal(far, v)  # far apart: no change


def test_contact_slide_separates_a_stacked_pair() -> None:
    """Agent 0 inside (C > C0 side), agent 1 just outside it: they slide opposite ways."""
    normal = np.array([[-1.0, 0.0], [-1.0, 0.0]])  # grad(C - C0) points inwards (to -x)
    tangent = np.array([[0.0, -1.0], [0.0, -1.0]])
    rel = np.array([[[0.05, 0.0]], [[-0.05, 0.0]]])
    pushes = laws.sparsing_pushes(rel, np.ones((2, 1)), 5.0, 0.5, 0.3)
    slide = laws.contact_slide(pushes, rel, normal, tangent)[:, 0]
    assert slide[0] @ slide[1] < 0  # opposite directions along the boundary
    assert abs(slide[0] @ normal[0]) == 0.0


def test_goal_descent_decreases_p() -> None:
    """With the exact gradient grad(C - C0), a small step of eq. (1)'s goal term lowers P."""
    world = _world("paper_2d_swarm")
    obs = world.observe()[0].astype(np.float64)
    lay = world.layout
    gradient = obs[:, lay["grad_C"]] - obs[:, lay["grad_C0"]]
    v = laws.goal_descent(obs[:, lay["C"]][:, 0], obs[:, lay["C0"]][:, 0], gradient, 1.0)
    p_before = laws.goal_potential(world.sensing.c[0], world.sensing.sample.level[0])
    world.step((1e-3 * v / world.config.dt)[None])  # a displacement of 1e-3 * v
    p_after = laws.goal_potential(world.sensing.c[0], world.sensing.sample.level[0])
    assert np.all(p_after < p_before)


def test_tangential_term_guard_and_direction() -> None:
    g = np.array([[0.0, 0.0], [-2.0, 0.0]])
    t = laws.tangential_term(g, 2.0)
    assert np.all(t[0] == 0.0)
    np.testing.assert_allclose(t[1], [0.0, -2.0])  # perp(a, b) = (-b, a), unit, times omega


# ------------------------------------------------------------------------------------ targets
def _run_with_min_pair(world: World, policy, steps: int) -> tuple[np.ndarray, np.ndarray, float]:
    times, errors, closest = [], [], np.inf
    for _ in range(steps):
        world.step(policy.act_batch(world.observe()))
        times.append(world.t[0])
        errors.append(world.sensing.relative_error[0].copy())
        closest = min(closest, float(world.metrics()["min_pair_distance"][0]))
    return np.asarray(times), np.asarray(errors), closest


#: The paper's figures, typed in from its text (Sec. IV and V).
ARRIVAL_TIME = 0.63  # Figs. 5-6: the swarm is on the boundary by t = 0.63
SWARM_ERROR = 0.02  # Fig. 7: relative error below 2% after that
MOVING_MEAN = {0.1: 0.036, 0.15: 0.053}  # Sec. IV: average error 3.6% (A0 = 0.1), 5.3% (A0 = 0.15)
ERROR_3D = 0.05  # Sec. V and Fig. 12: below 5%


def _start_error(world: World) -> np.ndarray:
    """Every agent's relative error at the reset, ``(N,)``: an accuracy test checks that this
    start fails it."""
    return world.sensing.relative_error[0].copy()


def test_swarm_target_tuned() -> None:
    """paper_2d_swarm, full information: every agent within 5% at t = 0.63 and every agent below
    the paper's 2% after that; no two agents closer than the minimum distance."""
    world = _world("paper_2d_swarm")
    assert _start_error(world).min() > 0.05  # every agent starts off by more than 5%
    times, err, closest = _run_with_min_pair(world, make_policy("snake", world), 300)
    k = int(np.argmin(np.abs(times - ARRIVAL_TIME)))
    assert err[k].max() < 0.05
    assert err[k:].max() < SWARM_ERROR
    assert closest >= world.config.min_distance


def test_swarm_target_on_the_paper_information_set() -> None:
    """paper_2d_swarm with observe="paper" (no grad_C0): every agent within 5% at t = 0.63 and
    every agent below the paper's 2% after that, as on the full set."""
    world = _world("paper_2d_swarm", observe="paper")
    pol = make_policy("snake", world)
    assert "grad_C0" not in pol.layout and pol.tangent_source() == "ring" and pol.alpha == 0.05
    assert _start_error(world).min() > 0.05
    times, err, closest = _run_with_min_pair(world, pol, 600)
    k = int(np.argmin(np.abs(times - ARRIVAL_TIME)))
    assert err[k].max() < 0.05
    assert err[k:].max() < SWARM_ERROR
    assert closest >= world.config.min_distance


@pytest.mark.parametrize("a0", [0.1, 0.15])
@pytest.mark.parametrize("observe", ["full", "paper"])
def test_time_varying_target_tuned(a0: float, observe: str) -> None:
    """paper_2d_time_varying: the mean error of all agents after t = 1 below the paper's average
    (3.6% at A0 = 0.1, 5.3% at 0.15), and every agent within 5% at every step after t = 1, on
    both information sets (on the paper set thanks to the goal's priority, PAPER_SET_RING)."""
    world = _world("paper_2d_time_varying", A0=a0, observe=observe)
    assert _start_error(world).mean() > MOVING_MEAN[a0] and _start_error(world).min() > ERROR_3D
    times, err, closest = _run_with_min_pair(world, make_policy("snake", world), 250)
    assert err[times >= 1.0].mean() < MOVING_MEAN[a0]
    assert err[times >= 1.0].max() < ERROR_3D  # every agent within 5%
    assert closest >= world.config.min_distance


def test_time_varying_paper_set_needs_the_goal_priority() -> None:
    """The check above can fail: on the paper set at A0 = 0.15 without the goal's priority and
    with the full-set contact radius (the law before PAPER_SET_RING), an agent lags more than 5%
    off after t = 1 (15% at t = 1.03, seed 0)."""
    world = _world("paper_2d_time_varying", A0=0.15, observe="paper")
    times, err, _ = _run_with_min_pair(world, make_policy("snake", world, priority_band=None, contact_radius=0.1), 150)
    assert err[times >= 1.0].max() > ERROR_3D


def test_3d_curve_tuned() -> None:
    """paper_3d_curve, full information: every agent within 5% of the curve after t = 1."""
    world = _world("paper_3d_curve")
    assert _start_error(world).max() > ERROR_3D
    times, err, closest = _run_with_min_pair(world, make_policy("snake", world), 150)
    assert err[times >= 1.0].max() < ERROR_3D
    assert closest >= world.config.min_distance


def test_3d_curve_travelled_both_ways() -> None:
    """Sec. V: "the target curve is traveled by the swarmers in opposite directions". With
    both_ways, agents 0-6 advance along the curve's tangent and agents 7-13 against it, each
    more than a lap in 10 time units (the curve is 7.64 long), and every agent stays within 5%
    of the curve after t = 1."""
    from baselines import both_ways

    world = _world("paper_3d_curve")
    assert _start_error(world).max() > ERROR_3D
    pol = both_ways("snake", world)
    along = np.zeros(world.n_agents)
    errors = []
    for _ in range(1000):
        x0, tangent = world.positions[0].copy(), world.sensing.sample.tangent[0].copy()
        world.step(pol.act_batch(world.observe()))
        along += np.sum((world.positions[0] - x0) * tangent, axis=-1)
        errors.append(world.sensing.relative_error[0].copy())
    laps = along / 7.64
    assert (laps[:7] > 1).all() and (laps[7:] < -1).all()
    assert np.asarray(errors)[100:].max() < ERROR_3D


def test_policy_per_agent_picks_each_agents_law() -> None:
    from baselines import PolicyPerAgent

    class Constant:
        def __init__(self, v):
            self.v = v

        def act_batch(self, obs):
            return np.full(obs.shape[:-1] + (2,), self.v)

    pol = PolicyPerAgent([Constant(1.0), Constant(-1.0)], np.array([0, 1, 1, 0]))
    np.testing.assert_array_equal(pol.act_batch(np.zeros((2, 4, 3)))[..., 0], [[1, -1, -1, 1]] * 2)
    with pytest.raises(ValueError, match=r"groups must lie in 0 .. 1"):
        PolicyPerAgent([Constant(1.0), Constant(-1.0)], np.array([0, 2]))
    with pytest.raises(ValueError, match=r"shaped \(..., 4, D\)"):
        pol.act_batch(np.zeros((1, 3, 3)))


def test_3d_moving_surface_mean_on_the_paper_set() -> None:
    """paper_3d_time_varying with observe="paper": the mean of all 125 agents after t = 1 below
    the paper's 5% (every agent: test_the_surface_reaches_the_sphere)."""
    world = _world("paper_3d_time_varying", observe="paper")
    assert _start_error(world).mean() > ERROR_3D
    times, err, _ = _run_with_min_pair(world, make_policy("snake", world), 150)
    assert err[times >= 1.0].mean() < ERROR_3D


@pytest.mark.parametrize("observe", ["full", "paper"])
@pytest.mark.parametrize("scenario", ["paper_3d_surface", "paper_3d_time_varying", "paper_3d_deforming"])
def test_the_surface_reaches_the_sphere(scenario: str, observe: str) -> None:
    """Every one of the 125 agents within 5% of the sphere at every step after t = 1, static,
    moving and deforming, on both information sets (the tuned surface snake,
    policies.SURFACE_TUNED), from a start 20% inside it (on the moving fields, the sphere has
    moved by t = 0: most agents, not all, start more than 5% off)."""
    world = _world(scenario, observe=observe)
    assert (_start_error(world) > ERROR_3D).sum() >= 100
    times, err, _ = _run_with_min_pair(world, make_policy("snake", world), 400)
    assert err.shape[1] == 125 and err[times >= 1.0].max() < ERROR_3D


def test_the_surface_stops_at_spurious_roots_without_the_tuned_goal() -> None:
    """The check above can fail: the surface snake descending the exact gradient grad(C - C0)
    with k_n = 40 and no escape (the tuned law before SURFACE_TUNED) leaves agents of
    paper_3d_surface on the inner sheets where C = C0 (15 of 125 at t = 10, seed 0; at least 10
    by t = 4); descending along grad C without the escape still leaves some more than 5% off
    after t = 1."""
    world = _world("paper_3d_surface")
    exact = make_policy("snake", world, goal_gradient="C-C0", k_n=40.0, k_out=0.0)
    _, err, _ = _run_with_min_pair(world, exact, 400)
    assert (err[-1] > ERROR_3D).sum() >= 10
    world = _world("paper_3d_surface")
    times, err, _ = _run_with_min_pair(world, make_policy("snake", world, k_out=0.0), 400)
    assert err[times >= 1.0].max() > ERROR_3D


def test_neighbour_sphere_and_lag() -> None:
    """laws.neighbour_sphere recovers a sphere from 12 points on it; laws.lag_weight is 0 for an
    agent on its neighbours' sphere, 1 for one 10% inside it (threshold 3%), pointing away from
    the centre, and 0 where the fit is undefined (no live links)."""
    rng = np.random.default_rng(3)
    centre, rho = np.array([0.3, -0.2, 0.5]), 1.3
    u = rng.normal(size=(13, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    points = centre + rho * u
    agent, links = points[0], points[1:]
    fit_c, fit_r = laws.neighbour_sphere((links - agent)[None], np.ones((1, 12)))
    np.testing.assert_allclose(fit_c[0] + agent, centre, atol=1e-9)
    np.testing.assert_allclose(fit_r[0], rho, atol=1e-9)
    weight, _ = laws.lag_weight(fit_c, fit_r, 0.03)
    assert weight[0, 0] == pytest.approx(0.0, abs=1e-9)
    inside = centre + 0.9 * rho * u[0]
    fit_c, fit_r = laws.neighbour_sphere((links - inside)[None], np.ones((1, 12)))
    weight, outward = laws.lag_weight(fit_c, fit_r, 0.03)
    assert weight[0, 0] == 1.0
    np.testing.assert_allclose(outward[0], u[0], atol=1e-9)
    fit_c, fit_r = laws.neighbour_sphere(np.zeros((1, 12, 3)), np.zeros((1, 12)))
    assert laws.lag_weight(fit_c, fit_r, 0.03)[0][0, 0] == 0.0


def test_goal_priority() -> None:
    """laws.goal_priority removes only the part of a force against the goal's direction."""
    goal = np.array([[2.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
    force = np.array([[-3.0, 1.0], [3.0, 1.0], [-3.0, 1.0]])
    out = laws.goal_priority(force, goal, np.array([[1.0], [1.0], [1.0]]))
    np.testing.assert_allclose(out, [[0.0, 1.0], [3.0, 1.0], [-3.0, 1.0]])
    half = laws.goal_priority(force[:1], goal[:1], np.array([[0.5]]))
    np.testing.assert_allclose(half, [[-1.5, 1.0]])


def test_spurious_roots_of_the_radial_target() -> None:
    """Why not every agent reaches the sphere (PAPER_NOTES item 11): with C0 taken at the radial
    projection on the unit sphere, C(r u) = C0 also holds inside it on some of the surface's
    start rays, so P = (C - C0)^2 is zero there and a descent on it can stop there. Counted on
    the 125 start rays of the 5 x 25 grid, for 0 < r < 0.99 (3 of them between the start radius
    0.8 and the sphere)."""
    world = _world("paper_3d_surface")
    u = world.positions[0] / np.linalg.norm(world.positions[0], axis=-1, keepdims=True)
    c_on_sphere, _ = world.field.evaluate(u[None], world.t)
    r = np.linspace(0.01, 0.99, 400)
    c_inside, _ = world.field.evaluate((r[:, None, None] * u[None]).reshape(1, -1, 3), world.t)
    f = c_inside.reshape(r.size, -1) - c_on_sphere
    rays_with_a_root = int((np.diff(np.sign(f), axis=0) != 0).any(axis=0).sum())
    assert rays_with_a_root == 8  # PAPER_NOTES item 11: 8 of the 125 start rays


def test_sparsing_keeps_min_distance() -> None:
    """Eq. (1) with sparsing on paper_2d_sparsing (four agents started 0.05 apart)."""
    world = _world("paper_2d_sparsing")
    _, err, closest = _run_with_min_pair(world, make_policy("gradient-tangent", world, sparsing=True), 300)
    assert closest >= world.config.min_distance
    assert err[-100:].max() < 0.05


@pytest.mark.parametrize("name", ["gradient-tangent", "gradient-tangent-faithful"])
def test_gradient_tangent_travels_along_the_env_tangent(name: str) -> None:
    """Eq. (1) with its default omega travels the paper's way round the circle, the direction the
    env's tangent (and its progress reward) points: from the paper's start, over 100 steps the
    mean speed along that tangent is well above half of omega; the tuned law, on the boundary,
    earns nearly the full progress reward."""
    env = swarm_env.parallel_env("paper_2d_single")
    obs, _ = env.reset(seed=0)
    pol = make_policy(name, env)
    along, progress = [], []
    for _ in range(100):
        tangent = env.world.sensing.sample.tangent[0, 0].copy()
        x = env.positions[0].copy()
        obs, _, _, _, info = env.step(pol(obs))
        along.append((env.positions[0] - x) @ tangent / env.config.dt)
        progress.append(info["agent_0"]["reward_progress"])
    assert np.mean(along) > 0.5 * abs(pol.constants.omega)
    if name == "gradient-tangent":
        assert np.mean(progress[50:]) > 0.9


def test_tuned_contact_push_slides_a_stacked_pair_apart() -> None:
    """The tuned law's contact behaviour (module table: closer than ``contact_radius`` the full push
    acts, with a slide apart): two agents 0.08 apart, one just inside the circle and one just
    outside on the same radius, get opposite tangential commands (the one whose neighbour lies
    on the ``grad(C - C0)`` side forward, the other backward), and within three steps they are
    apart along the boundary, the inner one behind."""
    env = swarm_env.parallel_env("paper_2d_sparsing", n_agents=2, start_points=((0.3, 0.5), (0.35, 0.5)))
    pol = make_policy("gradient-tangent", env, sparsing=True)
    for angle in (0.0, 1.0, 2.5, -2.0):
        u = np.array([np.cos(angle), np.sin(angle)])
        obs, _ = env.reset(seed=0, options={"start_positions": [1.96 * u, 2.04 * u]})
        tangent = env.world.sensing.sample.tangent[0]
        actions = pol(obs)
        along = [actions[a] @ tangent[i] for i, a in enumerate(["agent_0", "agent_1"])]
        normal = obs["agent_1"][env.obs_layout["grad_C"]] - obs["agent_1"][env.obs_layout["grad_C0"]]
        assert normal @ (env.positions[0] - env.positions[1]) > 0  # agent 1 sees agent 0 on the normal side
        assert along[1] > pol.constants.omega and along[0] < 0, (angle, along)
        for _ in range(3):
            obs, *_ = env.step(pol(obs))
        p = env.world.positions[0]
        behind = np.angle(np.exp(1j * (np.arctan2(p[0, 1], p[0, 0]) - np.arctan2(p[1, 1], p[1, 0]))))
        assert 2.0 * behind > pol.constants.contact_radius, (angle, behind)  # arc on the radius-2 circle


def _law_for(scenario: str) -> str:
    cfg = make_config(scenario)
    return "gradient-tangent" if cfg.topology.kind == "none" else "snake"


@pytest.mark.parametrize("scenario", list_scenarios())
@pytest.mark.parametrize("setting", ["", "-faithful"])
def test_every_scenario_runs_without_nan(scenario: str, setting: str) -> None:
    world = _world(scenario)
    pol = make_policy(_law_for(scenario) + setting, world)
    for _ in range(30):
        actions = pol.act_batch(world.observe())
        assert np.isfinite(actions).all()
        world.step(actions)
    assert np.isfinite(world.positions).all()


# ------------------------------------------------------------------------------------ make_policy
def test_make_policy_names_and_classes() -> None:
    ring = _world("paper_2d_swarm")
    grid = _world("paper_3d_surface")
    single = _world("paper_2d_single")
    assert isinstance(make_policy("snake", ring), SnakePolicy)
    assert make_policy("snake", ring).setting == "tuned"
    assert make_policy("snake-faithful", ring).constants.k_p == 1.0
    assert isinstance(make_policy("snake", grid), SurfaceSnakePolicy)
    assert isinstance(make_policy("surface-snake-faithful", grid), SurfaceSnakePolicy)
    assert isinstance(make_policy("gradient-tangent", single), GradientTangentPolicy)
    assert make_policy("gradient-tangent-faithful", single).constants.tangent == "C"
    assert isinstance(make_policy("random", single), RandomPolicy)
    assert set(POLICY_NAMES) >= {
        "snake",
        "snake-faithful",
        "surface-snake",
        "surface-snake-faithful",
        "gradient-tangent",
        "gradient-tangent-faithful",
    }
    with pytest.raises(ValueError, match="unknown policy 'snek'.*snake-faithful"):
        make_policy("snek", ring)
    with pytest.raises(ValueError, match="ring topology"):
        make_policy("snake", single)


def test_dict_interface_on_pettingzoo_env() -> None:
    env = swarm_env.parallel_env("paper_2d_swarm")
    obs, _ = env.reset(seed=0)
    start = float(env.metrics()["mean_relative_error"])
    pol = make_policy("snake", env)
    for _ in range(5):
        actions = pol(obs)
        assert set(actions) == set(env.agents)
        batch = pol.act_batch(np.stack([obs[a] for a in env.agents]))
        np.testing.assert_allclose(np.stack([actions[a] for a in env.agents]), batch, rtol=1e-6, atol=1e-5)
        obs, *_ = env.step(actions)
    # the swarm starts on the radius-0.4 ring inside the radius-2 circle (Sec. IV): mean error
    # 1 - 0.4 / 2 = 0.8, which the bound below fails; five steps at the goal's speed cap of 10
    # close about a quarter of the gap
    assert start == pytest.approx(1 - 0.4 / 2)
    assert env.metrics()["mean_relative_error"] < 0.7


def test_random_policy_is_seeded_and_bounded() -> None:
    world = _world("paper_2d_swarm")
    a = make_policy("random", world, seed=3).act_batch(world.observe())
    b = make_policy("random", world, seed=3).act_batch(world.observe())
    np.testing.assert_array_equal(a, b)
    assert a.shape == (1, 25, 2) and np.abs(a).max() <= world.config.v_max


def test_law_constants_are_one_record_of_a_setting():
    """Every law holds its constants in one frozen :class:`LawConstants`: the setting's defaults
    (module table), a given value in place of one, ``None`` keeping the setting's."""
    from baselines.policies import SETTING_DEFAULTS

    for setting in ("faithful", "tuned"):
        record = LawConstants.of(setting)
        for name, value in SETTING_DEFAULTS[setting].items():
            if name != "k_s":  # the ring's own constant, not a shared one
                assert getattr(record, name) == value, (setting, name)
    assert LawConstants.of("tuned", cr=None).cr == 5.0 and LawConstants.of("tuned", cr=3).cr == 3.0
    assert LawConstants.of("faithful", goal_speed=2).goal_speed == 2.0
    record = LawConstants.of("tuned")
    with pytest.raises(dataclasses.FrozenInstanceError):
        record.k_p = 1.0
    ring = _world("paper_2d_swarm")
    pol = make_policy("snake", ring, cr=3.0)
    assert pol.constants == LawConstants.of("tuned", cr=3.0, dt=ring.config.dt)
    grid = _world("paper_3d_surface")
    surface = make_policy("surface-snake-faithful", grid)
    assert (surface.constants.omega, surface.constants.k_c, surface.constants.cutoff) == (0.0, 0.0, 0.05)
    assert not GradientTangentPolicy(ring.layout, 2).constants.sparsing


def test_law_constants_refuse_bad_values_by_name():
    for given, match in (
        ({"cr": -1.0}, r"cr must be a finite number >= 0, got -1.0"),
        ({"lr": 0.0}, r"lr must be a finite number > 0"),
        ({"k_n": float("nan")}, r"k_n must be a finite number"),
        ({"tangent": "grad"}, r"tangent must be one of \('C', 'C-C0'\), got 'grad'"),
        ({"omega": None}, r"omega must be a finite number"),
    ):
        with pytest.raises(ValueError, match=match):
            LawConstants.of("tuned", **given)
    with pytest.raises(TypeError, match=r"unknown law constant\(s\) gain; expected some of: k_p, k_n"):
        LawConstants.of("tuned", gain=1.0)
    with pytest.raises(ValueError, match=r"setting must be one of \('faithful', 'tuned'\), got 'best'"):
        LawConstants.of("best")
    ring = _world("paper_2d_swarm")
    with pytest.raises(TypeError, match="unknown law constant"):
        make_policy("snake", ring, gain=1.0)
    grid = _world("paper_3d_surface")
    with pytest.raises(TypeError, match="SurfaceSnakePolicy takes no omega"):
        make_policy("surface-snake", grid, omega=2.0)


@pytest.mark.parametrize("phi", [0.3, 1.0, 2.0, 4.0])
def test_the_paper_set_cannot_locate_the_curve(phi: float) -> None:
    """Why the paper's information set keeps the prescribed curve: with C0 taken at the nearest
    point of the curve of eq. (exquisite), C = C0 holds on a surface through the curve, not on
    the curve alone. Around the curve point at each phi, on the circle of radius 0.15 in the
    normal plane (15% off, relative to the unit sphere), there are points where C - C0 = 0 to
    float64 precision: there P = (C - C0)^2 = 0, so no goal built from P holds an agent on the
    curve rather than on that surface. What tells them apart is the derivative of C0 (withheld:
    grad_C0; on the curve grad C0 = (grad C . T) T) or the curve's position, which the paper gives
    its agents (Sec. I: "each agent has the position of the boundary")."""
    from swarm_env.targets import viviani_curve

    world = _world("paper_3d_curve", observe="paper")
    assert "grad_C0" not in world.layout
    p, d1, _ = viviani_curve(np.array(phi))
    tangent = d1 / np.linalg.norm(d1)
    n1 = np.cross(tangent, p)
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(tangent, n1)

    def difference(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = p + 0.15 * (np.cos(theta)[:, None] * n1 + np.sin(theta)[:, None] * n2)
        c, _ = world.field.evaluate(x[None], world.t)
        sample = world.target.evaluate(world.field, x[None], world.t)
        return c[0] - sample.level[0], sample.distance[0]

    theta = np.linspace(0.0, 2 * np.pi, 361)
    f, _ = difference(theta)
    k = int(np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))[0])
    lo, hi = theta[k], theta[k + 1]
    for _ in range(60):  # bisection on the sign change
        mid = 0.5 * (lo + hi)
        if np.sign(difference(np.array([mid]))[0][0]) == np.sign(difference(np.array([lo]))[0][0]):
            lo = mid
        else:
            hi = mid
    f_root, distance = difference(np.array([0.5 * (lo + hi)]))
    assert abs(f_root[0]) < 1e-12
    assert distance[0] == pytest.approx(0.15, abs=1e-9)  # 15% off the curve, yet P = 0


def test_the_curve_claim_holds_on_the_paper_set_both_ways() -> None:
    """Sec. V, Figs. 10-11, on the paper's information set (C, grad C, C0, the links and the
    prescribed curve, no grad_C0): the 14 agents travel the curve in both directions (agents 7-13
    the other way) and every agent stays within 5% for t >= 1."""
    from baselines import both_ways

    world = _world("paper_3d_curve", observe="paper")
    assert {"curve_offset", "curve_tangent"} <= set(world.layout) and "grad_C0" not in world.layout
    from swarm_env.episodes import run_episodes

    run = run_episodes(world, both_ways("snake", world), seed=0)
    after = run.t[1:, 0] >= 1.0 - 1e-9
    errors = run.relative_error[1:][after, 0]  # (T, 14): every agent
    assert errors.shape[1] == 14
    assert errors.max() < 0.05


def test_snake_off_the_blob_acts_without_numpy_warnings() -> None:
    """Off the gyre's blob the field is flat (``abs(grad C)`` near 0 in float32): the distance
    estimate is huge, the band weight 1, and no overflow warning reaches the user."""
    import warnings

    world = World(make_config("gyre_2d", n_agents=4), num_envs=1)
    far = np.array([[[1.9, 0.9], [1.9, 0.1], [0.1, 0.9], [0.1, 0.1]]])  # corners of the box, far off the blob
    world.reset(seed=0, positions=far)
    policy = make_policy("snake", world)
    obs = world.observe()
    assert np.abs(obs[..., world.layout["grad_C"]]).max() < 1e-6  # the flat field, or the test proves nothing
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        v = policy.act_batch(obs)
    assert np.isfinite(v).all()
