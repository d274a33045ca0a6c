"""Worlds past the paper: a field carried by the double gyre, and a boundary that splits and
merges (the flow's constants are typed in from the issue: A = 0.1, eps = 0.25, w = 2 pi / 10)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import swarm_env
from baselines import make_policy
from swarm_env.flows import DoubleGyre
from swarm_env.puffs import PuffField

A, EPS, OMEGA = 0.1, 0.25, 2 * math.pi / 10


def _psi(x, y, t):
    a = EPS * math.sin(OMEGA * t)
    f = a * x * x + (1 - 2 * a) * x
    return A * math.sin(math.pi * f) * math.sin(math.pi * y)


def test_double_gyre_is_the_stream_function_of_the_issue():
    gyre = DoubleGyre()
    rng = np.random.default_rng(0)
    h = 1e-6
    for _ in range(20):
        x, y, t = rng.uniform(0, 2), rng.uniform(0, 1), rng.uniform(0, 20)
        u, v = gyre.velocity(np.array([[[x, y]]]), np.array([t]))[0, 0]
        assert u == pytest.approx(-(_psi(x, y + h, t) - _psi(x, y - h, t)) / (2 * h), abs=1e-7)
        assert v == pytest.approx((_psi(x + h, y, t) - _psi(x - h, y, t)) / (2 * h), abs=1e-7)
        j = gyre.velocity_gradient(np.array([[[x, y]]]), np.array([t]))[0, 0]
        for d, step in enumerate(np.eye(2) * h):
            p = np.array([x, y])
            fd = (gyre.velocity(np.array([[p + step]]), np.array([t])) - gyre.velocity(np.array([[p - step]]), np.array([t])))[0, 0] / (2 * h)
            np.testing.assert_allclose(j[:, d], fd, atol=1e-7)
        assert abs(np.trace(j)) < 1e-12  # incompressible


def test_carried_field_gradient_matches_finite_differences():
    env = swarm_env.parallel_env("gyre_2d")
    env.reset(seed=0)
    field = env.world.field
    rng = np.random.default_rng(1)
    for t in (0.0, 2.5, 7.3, 13.0):
        pts = rng.uniform((0.0, 0.0), (2.0, 1.0), (1, 40, 2))
        tt = np.array([t])
        c, grad = field.evaluate(pts, tt)
        fd = [(field.evaluate(pts + s, tt)[0] - field.evaluate(pts - s, tt)[0]) / 2e-6 for s in np.eye(2) * 1e-6]
        np.testing.assert_allclose(grad, np.stack(fd, axis=-1), atol=1e-6)


def test_puff_heights_are_those_of_the_current_state():
    """The heights are computed once per state and reused by the evaluations at the same time; a
    later time, a restart or new weights (a reset's random blobs) give the heights of that state."""
    field = PuffField(np.array([[[0.6, 0.4], [1.2, 0.5]]]), np.array([[0.01 * np.eye(2), 0.02 * np.eye(2)]]),
                      np.array([[1.0, 2.0]]), DoubleGyre(), diffusivity=0.01)

    def fresh(t):
        _, s, _ = field.puffs_at(t)
        return field.weights0 * np.sqrt(np.linalg.det(field.shapes0) / np.linalg.det(s))

    for t in (0.5, 0.5, 1.0):
        np.testing.assert_allclose(field.puffs_at(np.array([t]))[2], fresh(np.array([t])), rtol=1e-14)
    assert field.puffs_at(np.array([1.0]))[2][0, 0] < 1.0  # diffusion lowers the heights
    field.weights0[0] = [3.0, 4.0]
    field.restart(np.array([0]))
    np.testing.assert_array_equal(field.puffs_at(np.array([0.0]))[2], [[3.0, 4.0]])


def test_puffs_follow_the_flow_and_keep_their_mass():
    """A puff's centre against an independent fine Euler integration of dc/dt = u; without
    diffusion det S is constant (the flow is incompressible)."""
    gyre = DoubleGyre()
    field = PuffField(np.array([[[0.6, 0.4]]]), np.array([[0.01 * np.eye(2)]]), np.ones((1, 1)), gyre)
    c, s, w = field.puffs_at(np.array([5.0]))
    ref, t = np.array([[[0.6, 0.4]]]), 0.0
    for _ in range(50000):
        ref = ref + 1e-4 * gyre.velocity(ref, np.array([t]))
        t += 1e-4
    np.testing.assert_allclose(c, ref, atol=1e-4)
    assert np.linalg.det(s[0, 0]) == pytest.approx(1e-4, rel=1e-6)
    assert w[0, 0] == pytest.approx(1.0, rel=1e-6)
    assert abs(s[0, 0, 0, 1]) > 1e-4  # sheared: no longer round


def _material_line(centre, radius, t_end, n=1000, dt=0.005):
    """The edge of a disk advected point by point by RK4 on the double gyre's velocity alone
    (typed in here from the stream function of the issue, not the package's flow): the exact
    transport of a blob's boundary, which a passive concentration's level set follows."""
    a, eps, w = 0.1, 0.25, 2 * math.pi / 10

    def u(p, t):
        s = eps * math.sin(w * t)
        f, fx = s * p[:, 0] ** 2 + (1 - 2 * s) * p[:, 0], 2 * s * p[:, 0] + 1 - 2 * s
        return np.stack([-math.pi * a * np.sin(math.pi * f) * np.cos(math.pi * p[:, 1]),
                         math.pi * a * np.cos(math.pi * f) * np.sin(math.pi * p[:, 1]) * fx], axis=-1)

    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    p = np.stack([centre[0] + radius * np.cos(theta), centre[1] + radius * np.sin(theta)], axis=-1)
    t = 0.0
    for _ in range(round(t_end / dt)):
        k1 = u(p, t)
        k2 = u(p + 0.5 * dt * k1, t + 0.5 * dt)
        k3 = u(p + 0.5 * dt * k2, t + 0.5 * dt)
        k4 = u(p + dt * k3, t + dt)
        p, t = p + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4), t + dt
    return p


def test_the_carried_blob_edge_stays_near_the_exact_material_line():
    """The puff transport is modelled: ``gyre_2d``'s edge ``C = 0`` at t = 4 (after the blob has
    been stretched to twice its length) is within 4% of the blob's radius of the exactly advected
    edge on average, and within 8% for 95% of its points. Measured: 3.0% and 7.1% at the default
    spacing 0.08; 3.8% and 10.0% at the first release's 0.06, which fails here."""
    env = swarm_env.parallel_env("gyre_2d")
    env.reset(seed=0)
    field = env.world.field
    edge = _material_line((0.7, 0.5), 0.25, 4.0)
    _, distance, _ = field.level_set(edge[None], np.array([4.0]), 0.0, 6, 0.1)
    off = distance[0] / 0.25
    assert off.mean() < 0.04 and np.percentile(off, 95) < 0.08, (off.mean(), np.percentile(off, 95))


def test_the_gyre_stretches_the_boundary():
    env = swarm_env.parallel_env("gyre_2d")
    env.reset(seed=0)
    world = env.world
    length0 = world.metrics()["boundary_length"][0]
    assert length0 == pytest.approx(2 * math.pi * 0.25, rel=0.05)  # a disk of radius 0.25
    world.t[:] = 10.0  # one period later
    world._sense()
    assert world.metrics()["boundary_length"][0] > 1.3 * length0


def test_the_gradient_law_tracks_the_carried_blob():
    env = swarm_env.parallel_env("gyre_2d", n_agents=12, max_cycles=600)
    law = make_policy("gradient-tangent", env)
    obs, _ = env.reset(seed=0)
    assert env.metrics()["mean_relative_error"] > 0.3  # the agents start inside the blob, 0.1 from its centre
    errors = []
    while env.agents:
        obs, *_ = env.step(law({a: obs[a] for a in env.agents}))
        errors.append(env.metrics()["max_relative_error"])
    assert max(errors[200:]) < 0.1  # every agent within 10% of the moving edge (radius 0.25)


def test_flow_velocity_block():
    env = swarm_env.parallel_env("gyre_2d", observe_flow=True)
    obs, _ = env.reset(seed=0)
    sl = env.obs_layout["flow_velocity"]
    w = env.world
    np.testing.assert_allclose(np.stack([obs[a][sl] for a in env.agents]), DoubleGyre().velocity(w.positions, w.t)[0],
                               rtol=1e-6)


def test_flow_velocity_block_in_the_local_frame_is_the_flow_in_normal_and_tangent_components():
    """The gradient frame keeps ``flow_velocity`` (before it dropped it): its two values are the
    flow's components along each agent's own ``n = grad C / abs(grad C)`` and ``t = perp(n)``."""
    from swarm_env.vector import BoundaryVecEnv

    env = BoundaryVecEnv("gyre_2d", 2, frame="gradient", observe_flow=True)
    obs = env.reset()
    w = env.world
    g = w.observe()[..., w.layout["grad_C"]].reshape(-1, 2)
    n = g / np.linalg.norm(g, axis=-1, keepdims=True)
    u = DoubleGyre().velocity(w.positions, w.t).reshape(-1, 2)
    expected = np.stack([np.sum(u * n, axis=-1), u[:, 1] * n[:, 0] - u[:, 0] * n[:, 1]], axis=-1)
    np.testing.assert_allclose(obs[:, env.obs_layout["flow_velocity"]], expected, rtol=1e-5, atol=1e-7)
    assert np.abs(expected).max() > 0.01  # the flow is not zero there


def test_random_gyre_draws_a_new_blob_per_reset_and_is_deterministic():
    env = swarm_env.parallel_env("random_gyre_2d")
    env.reset(seed=3)
    first = env.world.field.centres0.copy()
    env.reset()
    assert not np.array_equal(first, env.world.field.centres0)
    env.reset(seed=3)
    np.testing.assert_array_equal(first, env.world.field.centres0)


def _pinch_times():
    """When 2 exp(-s(t)^2) = 3/4 for s(t) = 0.6 + 0.5 (1 - cos(2 pi t / 10)): computed here."""
    s_pinch = math.sqrt(math.log(2 / 0.75))
    cos = 1 - (s_pinch - 0.6) / 0.5
    t1 = 10 * math.acos(cos) / (2 * math.pi)
    return t1, 10 - t1


def test_split_merge_changes_the_number_of_loops():
    t1, t2 = _pinch_times()
    env = swarm_env.parallel_env("split_merge_2d")
    env.reset(seed=0)
    world = env.world
    counts = {}
    for t in (0.5, t1 - 0.2, t1 + 0.2, 5.0, t2 - 0.2, t2 + 0.2, 9.5):
        world.t[:] = t
        world._sense()
        counts[round(t, 2)] = int(world.metrics()["components"][0])
    assert list(counts.values()) == [1, 1, 2, 2, 2, 1, 1], counts


def test_the_gradient_law_covers_both_loops_after_the_split():
    env = swarm_env.parallel_env("split_merge_2d", max_cycles=500)
    law = make_policy("gradient-tangent", env)
    obs, _ = env.reset(seed=0)
    while env.agents:
        obs, *_ = env.step(law({a: obs[a] for a in env.agents}))
    m = env.metrics()  # t = 5: two loops
    assert m["components"] == 2 and m["components_tracked"] == 2
    assert min(m["component_agents"][:2]) >= 8 and max(m["component_error"][:2]) < 0.02


def test_beyond_harness_measures_what_its_table_says(tmp_path):
    """The harness's figures against the record it ran (not its own strings)."""
    from baselines import beyond

    result = beyond.run("split_merge_2d", {}, "gradient-tangent", "none", steps=320)
    rec = result.record
    late = rec.t[:, 0] >= beyond.SETTLE
    err = rec.relative_error[late, 0]
    assert result.mean_error == pytest.approx(err.mean(axis=1).mean())
    assert result.worst_error == pytest.approx(err.max())
    assert len(result.recover_times) == 1  # t = 3.2 > the pinch at 2.15: one split
    assert result.topology == "none" and "links" not in result.information
    text = beyond.table([result])
    assert f"{100 * result.mean_error:.2f}%" in text


def test_snake_with_lengths_scaled_to_the_blob_tracks_the_gyre():
    """The tuned snake's sparsing, contact and governor lengths are the paper circle's (radius 2);
    divided by 8 for the gyre's blob (radius 0.25, baselines.beyond.GYRE_SNAKE) it reaches the
    edge and holds it through the first stretch, where the unscaled snake pushes agents off."""
    from baselines import beyond

    scaled = beyond.run("gyre_2d", {}, "snake", None, beyond.GYRE_SNAKE, "snake, lengths / 8", steps=400)
    plain = beyond.run("gyre_2d", {}, "snake", None, steps=400)
    assert scaled.law == "snake, lengths / 8" and "snake, lengths / 8" in beyond.table([scaled])
    assert scaled.mean_error < 0.02 < 0.1 < plain.mean_error


def test_the_episode_loop_records_the_targets_figures_only_when_asked():
    """Per-component figures cost several steps each: the loop records them only with
    target_metrics (the evaluation, which reads the swarm figures, does not pay for them)."""
    from swarm_env import World, episodes, make_config

    world = World(make_config("split_merge_2d"))
    law = make_policy("gradient-tangent", world)
    plain = episodes.run_episodes(world, law, seed=0, steps=3)
    full = episodes.run_episodes(world, law, seed=0, steps=3, target_metrics=True)
    assert set(plain.metrics) == set(world.swarm_metrics()) and "components" not in plain.metrics
    assert set(full.metrics) == set(world.metrics()) and full.metrics["components"].shape == (4, 1)
    for key in plain.metrics:
        np.testing.assert_array_equal(plain.metrics[key], full.metrics[key])


class _NumpyGyre:
    """The double gyre without its compiled form: puffs carried by it advance in numpy."""

    def __init__(self) -> None:
        self._gyre = DoubleGyre()

    def velocity(self, points, t):
        return self._gyre.velocity(points, t)

    def velocity_gradient(self, points, t):
        return self._gyre.velocity_gradient(points, t)


def _two_puff_fields(diffusivity):
    args = (np.array([[[0.6, 0.4], [1.2, 0.5], [0.0, 0.0]]]), np.array([[0.01 * np.eye(2), 0.02 * np.eye(2), np.eye(2)]]),
            np.array([[1.0, 2.0, 0.0]]))  # the third puff is padding
    return (PuffField(*[a.copy() for a in args], DoubleGyre(), diffusivity=diffusivity),
            PuffField(*[a.copy() for a in args], _NumpyGyre(), diffusivity=diffusivity))


@pytest.mark.parametrize("diffusivity", [0.0, 0.01])
def test_compiled_and_numpy_advance_agree(diffusivity):
    """A flow with a compiled form advances the puffs in one compiled pass; any other Python flow in
    numpy. The two are the same RK4 (to rounding), also after a restart to an earlier time; padding
    (zero weight) stays where it is in the compiled pass, height zero in both."""
    fast, slow = _two_puff_fields(diffusivity)
    assert fast._compiled is not None and slow._compiled is None
    for t in (0.5, 3.0, 7.25, 1.0, 12.0):
        for a, b in zip(fast.puffs_at(np.array([t])), slow.puffs_at(np.array([t]))):
            np.testing.assert_allclose(a[:, :2], b[:, :2], rtol=1e-11, atol=1e-13)
        assert fast.puffs_at(np.array([t]))[2][0, 2] == slow.puffs_at(np.array([t]))[2][0, 2] == 0.0
    pts = np.random.default_rng(2).uniform((0.0, 0.0), (2.0, 1.0), (1, 30, 2))
    for a, b in zip(fast.evaluate(pts, np.array([12.0])), slow.evaluate(pts, np.array([12.0]))):
        np.testing.assert_allclose(a, b, atol=1e-10)


def test_numpy_flow_scenario_runs():
    """gyre_2d with a Python flow (no compiled form) takes the numpy advance and tracks the same
    field as the compiled double gyre."""
    envs = [swarm_env.parallel_env("gyre_2d", flow=flow) for flow in (DoubleGyre(), _NumpyGyre())]
    obs = [env.reset(seed=3)[0] for env in envs]
    assert envs[1].world.field._compiled is None
    for _ in range(40):
        actions = {a: np.full(2, 0.05, dtype=np.float32) for a in envs[0].agents}
        obs = [env.step(actions)[0] for env in envs]
    np.testing.assert_allclose(np.stack(list(obs[0].values())), np.stack(list(obs[1].values())), atol=1e-6)


def test_compiled_level_set_is_the_numpy_one_where_newton_converges():
    """The carried field's compiled projection (PuffField.level_set) takes the Newton steps of
    LevelSetTarget's numpy path, which any field without it takes, wherever those steps converge;
    at the points they leave lost, the compiled path goes on to a point of the level set."""
    from swarm_env.targets import LevelSetTarget

    env = swarm_env.parallel_env("gyre_2d")
    env.reset(seed=0)
    field = env.world.field

    class Plain:  # the field's evaluate only
        def evaluate(self, points, t):
            return field.evaluate(points, t)

    target = LevelSetTarget(c0=0.0, max_step=0.1)
    rng = np.random.default_rng(4)
    lost_seen = 0
    for t in (0.0, 4.0, 9.5):
        tt = np.array([t])
        pts = rng.uniform((0.2, 0.1), (1.8, 0.9), (1, 50, 2))
        field.evaluate(pts, tt)  # as the world does just before the target: the first evaluation is reused
        fast = target.evaluate(field, pts, tt)
        slow = target.evaluate(Plain(), pts, tt)
        # lost, as the compiled path's docstring says: a last Newton step longer than 1e-4, or none
        # at all (a flat field) away from C = 0
        one_less = LevelSetTarget(c0=0.0, max_step=0.1, newton_steps=target.newton_steps - 1).evaluate(Plain(), pts, tt)
        c_end, _ = field.evaluate(slow.nearest, tt)
        last_step = np.linalg.norm(slow.nearest - one_less.nearest, axis=-1)
        converged = (last_step <= 1e-4) & ~((last_step == 0) & (c_end != 0))
        lost_seen += int((~converged).sum())
        for name in ("nearest", "distance", "tangent"):
            np.testing.assert_allclose(getattr(fast, name)[converged], getattr(slow, name)[converged], atol=1e-12,
                                       err_msg=name)
        for name in ("level", "level_grad"):
            np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
        c_fast, _ = field.evaluate(fast.nearest, tt)
        np.testing.assert_allclose(c_fast[~converged], 0.0, atol=1e-6)  # the lost points land on C = 0
        field._known = None  # and without the reuse
        np.testing.assert_allclose(target.evaluate(field, pts, tt).nearest, fast.nearest, atol=1e-12)
    assert lost_seen > 10  # the draw does test both kinds of point


def _contour_distance(field, points, t, c0=0.0, box=(-3.0, 3.0, -3.0, 3.0), cells=1501):
    """The distance from each point ``(K, 2)`` to ``C = c0`` on the contour lines of a fine grid."""
    import contourpy

    x, y = np.linspace(box[0], box[1], cells), np.linspace(box[2], box[3], cells)
    xx, yy = np.meshgrid(x, y)
    grid = np.ascontiguousarray(np.stack([xx.ravel(), yy.ravel()], -1)[None])
    c, _ = field.evaluate(grid, np.array([t]))
    lines = np.concatenate(contourpy.contour_generator(x, y, c[0].reshape(xx.shape)).lines(c0))
    return np.sqrt(((points[:, None, :] - lines[None]) ** 2).sum(-1)).min(axis=1)


@pytest.mark.parametrize("scenario", ["gyre_2d", "random_gyre_2d"])
def test_the_gyre_distance_is_the_true_distance_far_from_the_blob_too(scenario):
    """Off the blob the field is flat (C = tanh(-offset) to the last digit) and the Newton steps
    cannot move; between, they are cut to max_step. The world's distance to C = 0 is, at every
    point, at least the distance to the contour of a fine grid (it is that of a point of the level
    set) and at most 1.2 times it, and the median point's is that distance to 1%: near the blob,
    far from it and inside it. (Version 0 reported 0 for the flat points, and at most 0.2 for the
    others.)"""
    from swarm_env import World, make_config

    world = World(make_config(scenario), 1)
    world.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(150):  # stretch the blob a while
        world.step(rng.normal(0.0, 0.05, world.positions.shape))
    blob = world.positions[0].mean(axis=0)
    n = world.n_agents
    radius = np.linspace(0.02, 2.0, n)
    angle = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    world.positions[0] = blob + radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], -1)
    world.step(np.zeros(world.positions.shape))
    alive = world.alive[0]
    got = world.sensing.sample.distance[0][alive]
    truth = _contour_distance(world.env_field(0), world.positions[0][alive], float(world.t[0]))
    grad = world.observe()[0, alive, world.layout["grad_C"]]
    assert (np.abs(grad).max(axis=-1) < 1e-6).sum() >= 3  # some points do sit on the flat field
    assert np.all(got >= truth - 2e-3) and np.all(got <= 1.2 * truth + 2e-3)
    assert abs(np.median(got / truth) - 1.0) < 0.01
    np.testing.assert_allclose(world.sensing.relative_error[0][alive], got / 0.25, rtol=1e-12)


def test_lockstep_envs_share_one_advance():
    """gyre_2d's puffs are the same in every env, so envs in lockstep advance once; the states are
    bit for bit those of envs advanced each on its own, also after one env is reset."""
    from swarm_env import World, make_config

    worlds = [World(make_config("gyre_2d"), 3) for _ in range(2)]
    worlds[1].field.shared = False
    assert worlds[0].field.shared
    for world in worlds:
        world.reset(seed=0)
        rng = np.random.default_rng(0)
        for i in range(60):
            world.step(rng.normal(0, 0.05, world.positions.shape))
            if i == 30:
                world.reset(envs=np.array([1]))
    for a, b in zip(worlds[0].field.puffs_at(worlds[0].t), worlds[1].field.puffs_at(worlds[1].t)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(worlds[0].positions, worlds[1].positions)


def test_lockstep_advance_integrates_one_env():
    """In lockstep the compiled advance integrates env 0 and copies it: it reports every env as
    changed, and a later env's own integration is not needed (its state is env 0's)."""
    from swarm_env import World, make_config
    from swarm_env.kernels.carried import advance_puffs

    world = World(make_config("gyre_2d"), 8)
    world.reset(seed=0)
    field = world.field
    st = field._state
    rates, params = field._compiled
    changed = advance_puffs(rates, st["c"], st["s"], st["w"], field.centres0, field.shapes0, field.weights0,
                            st["t"], np.full(8, 0.5), 0.01, 0.0, params, True)
    assert changed == 8
    for key in ("c", "s", "w", "t"):
        np.testing.assert_array_equal(st[key], np.broadcast_to(st[key][:1], st[key].shape))


def test_snapshot_restore_of_a_carried_field():
    """A snapshot holds the puffs' state (and the reuse of the last evaluation): after a restore
    the same actions give the same trajectory, bit for bit."""
    from swarm_env import World, make_config

    world = World(make_config("gyre_2d"), 2)
    world.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        world.step(rng.normal(0, 0.05, world.positions.shape))
    snap = world.snapshot()
    for _ in range(10):
        world.step(np.full(world.positions.shape, 0.1))
    ahead = world.positions.copy()
    world.restore(snap)
    for _ in range(10):
        world.step(np.full(world.positions.shape, 0.1))
    np.testing.assert_array_equal(world.positions, ahead)


def test_puff_kernels_serial_and_parallel_builds_agree():
    """The carried field's batch kernels give the same bits from their serial and parallel builds
    (which one runs depends on the batch size)."""
    from swarm_env import World, make_config
    from swarm_env.kernels import carried as kc

    world = World(make_config("gyre_2d"), 8)
    world.reset(seed=0)
    c, s, h = world.field.puffs_at(world.t + 3.0)
    pts = np.ascontiguousarray(world.positions + np.random.default_rng(0).normal(0, 0.1, world.positions.shape))
    t = world.t + 3.0
    outs = []
    for field_build, level_build in ((kc._puff_field_serial, kc._puff_level_set_serial),
                                     (kc._puff_field_parallel, kc._puff_level_set_parallel)):
        conc, grad = np.empty((8, 25)), np.empty((8, 25, 2))
        field_build(pts, c, s, h, 0.75, conc, grad)
        near, dist, tan = np.empty((8, 25, 2)), np.empty((8, 25)), np.empty((8, 25, 2))
        level_build(pts, t, c, s, h, 0.75, 0.0, 3, 0.1, *kc.NOT_KNOWN, near, dist, tan)
        outs.append((conc, grad, near, dist, tan))
    for a, b in zip(*outs):
        np.testing.assert_array_equal(a, b)


def test_a_flow_of_ones_own_with_a_compiled_form():
    """Any flow may bring its compiled rates (a numba function): the advance is built for it, and
    gives the numpy advance's puffs; rates that are not compiled are a TypeError."""
    from numba import njit

    @njit
    def shear_rates(x, y, t, params):
        return params[0] * y, 0.0, 0.0, params[0], 0.0, 0.0  # u = (k y, 0)

    class Shear:
        def velocity(self, points, t):
            return np.stack([0.3 * points[..., 1], np.zeros(points.shape[:-1])], axis=-1)

        def velocity_gradient(self, points, t):
            j = np.zeros(points.shape + (2,))
            j[..., 0, 1] = 0.3
            return j

    class CompiledShear(Shear):
        def compiled(self):
            return shear_rates, np.array([0.3])

    args = (np.array([[[0.5, 0.4]]]), np.array([[0.01 * np.eye(2)]]), np.ones((1, 1)))
    fast = PuffField(*[a.copy() for a in args], CompiledShear())
    slow = PuffField(*[a.copy() for a in args], Shear())
    for a, b in zip(fast.puffs_at(np.array([2.0])), slow.puffs_at(np.array([2.0]))):
        np.testing.assert_allclose(a, b, rtol=1e-12)
    np.testing.assert_allclose(fast.puffs_at(np.array([2.0]))[0][0, 0], [0.5 + 0.3 * 0.4 * 2.0, 0.4])

    class NotCompiled(Shear):
        def compiled(self):
            return (lambda x, y, t, params: (0.0,) * 6), np.zeros(1)

    with pytest.raises(TypeError, match="numba function"):
        PuffField(*[a.copy() for a in args], NotCompiled())


def test_carried_env_pickles_and_shared_needs_equal_puffs():
    """A gyre env pickles (its field holds the flow and plain arrays, the compiled advance is
    looked up by the flow's rates); ``shared`` with puffs that differ between envs is an error."""
    import pickle

    env = swarm_env.parallel_env("gyre_2d")
    obs, _ = env.reset(seed=0)
    again = pickle.loads(pickle.dumps(env))
    step = {a: np.full(2, 0.1, dtype=np.float32) for a in env.agents}
    np.testing.assert_array_equal(np.stack(list(env.step(step)[0].values())), np.stack(list(again.step(step)[0].values())))
    with pytest.raises(ValueError, match="same puffs"):
        PuffField(np.array([[[0.5, 0.5]], [[0.6, 0.5]]]), np.broadcast_to(0.01 * np.eye(2), (2, 1, 2, 2)).copy(),
                  np.ones((2, 1)), DoubleGyre(), shared=True)


@pytest.mark.parametrize("name", ["deepsets_split_merge_2d", "deepsets_random_gyre_2d"])
def test_committed_beyond_policies_load_and_act(name):
    """The shipped policies the "RL there too" tables of docs/guides/beyond.md cite load from the package (no
    training) and drive a short episode on the scenario and observation they were trained for."""
    import json

    from agents import pretrained
    from agents.backends import make_any_policy
    from swarm_env import World, episodes, make_config

    run_dir = pretrained.directory(name)
    config = json.loads((run_dir / "config.json").read_text())
    extra = {"observe_flow": True} if config["world_overrides"].get("observe_flow") else {}
    world = World(make_config(config["scenario"], max_cycles=40, start_jitter=0.05, **extra), num_envs=2)
    record = episodes.run_episodes(world, make_any_policy(f"pretrained:{name}", world), seed=1)
    assert record.steps == 40 and np.isfinite(record.actions).all()
    if name == "deepsets_random_gyre_2d":
        # trained on random_gyre_2d-v0, which counted a point off the blob (a flat field) as on its
        # edge: it learned to leave the blob, and on v1 its error grows (the benchmark reports it)
        assert record.relative_error[-1].mean() > record.relative_error[0].mean()
    else:
        assert record.relative_error[-1].mean() < record.relative_error[0].mean()  # towards the edge


@pytest.mark.parametrize("blobs", [float("nan"), ((float("nan"), 0.5, 0.2),), ((0.7, 0.5, -0.1),), "blob"])
def test_bad_blobs_are_refused_by_name_with_random_blobs_too(blobs):
    """The random gyre draws its blobs, but builds from the first fixed one's centre: a ``blobs``
    that is not (x, y, radius) triples is refused there too (it was a TypeError inside ``build``)."""
    from swarm_env.scenarios import make_config

    for scenario in ("random_gyre_2d", "gyre_2d"):
        with pytest.raises(ValueError, match=r"blobs must be one or more \(x, y, radius\) triples"):
            make_config(scenario, blobs=blobs)
    assert make_config("random_gyre_2d", blobs=()).field.blobs == ()  # none is fine when they are drawn
