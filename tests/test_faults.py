"""Faults: sensor noise, failures with ring re-linking, message loss, actuator lag."""

import numpy as np
import pytest

import swarm_env
from swarm_env import World, make_config


def _zero(env):
    return {a: np.zeros(env.config.dim) for a in env.agents}


def test_sensor_noise_changes_observations_not_rewards():
    clean = swarm_env.parallel_env("paper_2d_swarm")
    noisy = swarm_env.parallel_env("paper_2d_swarm_noisy")
    o1, _ = clean.reset(seed=0)
    o2, _ = noisy.reset(seed=0)
    lay = clean.obs_layout
    diff = np.array([o1[a][lay["grad_C"]] - o2[a][lay["grad_C"]] for a in clean.agents])
    assert 0.02 < diff.std() < 0.1  # std 0.05 per component
    np.testing.assert_allclose(
        np.array([o1[a][lay["C0"]] for a in clean.agents]), np.array([o2[a][lay["C0"]] for a in clean.agents]), atol=1e-6
    )
    _, r1, *_ = clean.step(_zero(clean))
    _, r2, *_ = noisy.step(_zero(noisy))
    assert r1 == pytest.approx(r2)


def test_noise_is_seeded():
    a = swarm_env.parallel_env("paper_2d_swarm_noisy")
    b = swarm_env.parallel_env("paper_2d_swarm_noisy")
    oa, _ = a.reset(seed=4)
    ob, _ = b.reset(seed=4)
    np.testing.assert_array_equal(oa["agent_3"], ob["agent_3"])
    oc, _ = b.reset(seed=5)
    assert not np.array_equal(oa["agent_3"], oc["agent_3"])


def test_scheduled_failures_remove_agents_and_the_ring_closes():
    env = swarm_env.parallel_env("paper_2d_swarm", failure_schedule=((0.05, 3), (0.05, 4)))
    env.reset(seed=0)
    for step in range(5):
        _, _, term, _, info = env.step(_zero(env))
        if step < 4:
            assert not any(term.values())
    assert term["agent_3"] and term["agent_4"] and info["agent_3"]["failed"]
    assert "agent_3" not in env.agents and len(env.agents) == 23
    links = env.world.sensing.link_idx[0]
    assert list(links[2]) == [0, 1, 5, 6]  # agent 2: i-2, i-1, then the next living ones
    assert list(links[5]) == [1, 2, 6, 7]


def test_failed_agents_leave_agents_in_their_failure_step():
    """With agent 1 failing at t = 0.02 and agent 4 at t = 0.05, each is terminated (flagged
    ``failed``) in exactly that step and leaves ``agents``; every step ``agents`` lists exactly
    the world's living agents, and the others are neither terminated nor flagged."""
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=5, failure_schedule=((0.02, 1), (0.05, 4)))
    env.reset(seed=0)
    fails_at = {2: "agent_1", 5: "agent_4"}
    for step in range(1, 8):
        acting = list(env.agents)
        _, _, term, _, info = env.step(_zero(env))
        assert set(term) == set(acting)
        assert [a for a in acting if term[a]] == ([fails_at[step]] if step in fails_at else [])
        if step in fails_at:
            assert info[fails_at[step]]["failed"]
        assert env.agents == [f"agent_{i}" for i in np.flatnonzero(env.world.alive[0])]
    assert env.agents == ["agent_0", "agent_2", "agent_3"]


def test_failure_rate_kills_about_the_expected_number():
    w = World(make_config("paper_2d_swarm", failure_rate=2.0, max_cycles=10**6), num_envs=40)
    w.reset(seed=0)
    for _ in range(50):  # t = 0.5: survival exp(-1)
        w.step(np.zeros((40, 25, 2)))
    assert w.alive.mean() == pytest.approx(np.exp(-1.0), abs=0.05)


def test_message_loss_keeps_stale_values_with_their_age():
    env = swarm_env.parallel_env("paper_2d_swarm", message_loss=0.5)
    obs, _ = env.reset(seed=0)
    lay = env.obs_layout
    assert "link_age" in lay and (obs["agent_0"][lay["link_age"]] == 0).all()
    ages = []
    for _ in range(30):
        obs, *_ = env.step({a: np.full(2, 0.5) for a in env.agents})
        ages.append(np.array([obs[a][lay["link_age"]] for a in env.agents]))
    ages = np.array(ages)
    assert 0.35 < (ages[-1] == 0).mean() < 0.65
    # a stale slot still shows the old relative position: every agent moved the same way, so
    # relative positions are unchanged; check the age counts up by one where nothing arrived
    grew = ages[1:] == ages[:-1] + 1
    reset = ages[1:] == 0
    assert (grew | reset).all()


def test_message_loss_observation_lags_the_truth():
    env = swarm_env.parallel_env("paper_2d_swarm", message_loss=0.9)
    env.reset(seed=1)
    rng = np.random.default_rng(0)
    for _ in range(10):
        obs, *_ = env.step({a: rng.normal(size=2) for a in env.agents})
    lay = env.obs_layout
    world = env.world
    true_rel = world.positions[0, world.sensing.link_idx[0]] - world.positions[0, :, None, :]
    seen = np.array([obs[a][lay["link_rel"]].reshape(4, 2) for a in env.agents])
    age = np.array([obs[a][lay["link_age"]] for a in env.agents])
    fresh = age == 0
    np.testing.assert_allclose(seen[fresh], true_rel[fresh], atol=1e-5)
    assert np.abs(seen[~fresh] - true_rel[~fresh]).max() > 1e-3


def test_actuator_lag_is_first_order():
    env = swarm_env.parallel_env("paper_2d_single", actuation_lag=0.05, dt=0.01)
    env.reset(seed=0)
    x0 = env.positions.copy()
    env.step({"agent_0": np.array([1.0, 0.0])})
    np.testing.assert_allclose(env.positions - x0, [[0.01 * 0.2, 0.0]])  # v = 0.2 after one step


def test_actuator_lag_shorter_than_dt_reaches_the_command_without_overshoot():
    """tau < dt: the gain min(1, dt / tau) is 1, so the actual velocity is the command from the
    first step on, each step's displacement exactly dt * command (no overshoot, no oscillation)."""
    env = swarm_env.parallel_env("paper_2d_single", actuation_lag=0.004, dt=0.01)
    env.reset(seed=0)
    command = np.array([1.0, -0.5])
    for _ in range(3):
        x = env.positions.copy()
        env.step({"agent_0": command})
        np.testing.assert_allclose(env.positions - x, [0.01 * command], rtol=1e-12)
    np.testing.assert_allclose(env.world.velocity[0, 0], command, rtol=1e-12)


@pytest.mark.parametrize("kwargs,match", [
    ({"message_loss": 1.0}, "message_loss"),
    ({"noise_c": -0.1}, "noise_c"),
    ({"failure_schedule": ((1.0, 99),)}, "failure_schedule"),
])
def test_bad_fault_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_config("paper_2d_swarm", **kwargs)


#: Each fault scenario's own fault, switched off.
FAULT_OFF = {
    "paper_2d_swarm_noisy": {"noise_c": 0.0, "noise_grad": 0.0},
    "paper_2d_swarm_failures": {"failure_schedule": ()},
    "paper_2d_swarm_lossy": {"message_loss": 0.0},
    "paper_2d_swarm_lag": {"actuation_lag": 0.0},
}


@pytest.mark.parametrize("scenario", sorted(FAULT_OFF))
def test_fault_scenarios_run_deterministically(scenario):
    """The same seed gives the same rewards, positions and observations (faults and random
    failures included); another seed does not; and switching the scenario's own fault off
    changes the observations (the fault acts)."""

    def run(seed, failure_rate=0.1, **overrides):
        env = swarm_env.parallel_env(scenario, failure_rate=failure_rate, max_cycles=400, **overrides)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(100)  # the same actions whatever the env's seed
        total, seen = 0.0, []
        blocks = [env.obs_layout[name] for name in ("C", "grad_C", "link_rel", "link_C", "proximity_rel")]
        while env.agents:
            seen += [np.sum([obs[a][b] for a in env.agents], axis=0) for b in blocks]
            obs, r, *_ = env.step({a: rng.normal(size=2) for a in env.agents})
            total += sum(r.values())
        return total, env.world.positions.copy(), np.concatenate(seen), int(env.world.alive.sum())

    a, b = run(2), run(2)
    assert a[0] == b[0] and a[3] == b[3]
    np.testing.assert_array_equal(a[1], b[1])
    np.testing.assert_array_equal(a[2], b[2])
    assert 0 < a[3] < 25  # the random failures happened, not to everyone
    other = run(3)  # the seed drives the faults' draws
    assert a[0] != other[0] and np.abs(a[2] - other[2]).max() > 1e-3
    # without random failures the fault is the only difference (the actions do not depend on it)
    on, off = run(2, failure_rate=0.0), run(2, failure_rate=0.0, **FAULT_OFF[scenario])
    assert on[2].shape == off[2].shape and np.abs(on[2] - off[2]).max() > 1e-3


@pytest.mark.parametrize("scenario", ["paper_2d_swarm_noisy", "paper_2d_swarm_lossy", "paper_2d_swarm_lag"])
def test_tuned_snake_keeps_tracking_under_faults(scenario):
    from benchmarks.faults import run

    r = run(scenario, steps=300)
    # every agent, not the swarm's mean alone: the worst agent after t = 1 within 5%
    assert r["mean_error"] < 0.05 and r["max_mean_error"] < 0.05 and r["worst_error"] < 0.05
    assert r["agents_over_5pct"] == 0


def test_ring_closes_and_respreads_after_failures():
    from benchmarks.faults import run

    r = run("paper_2d_swarm_failures", steps=300, failure_schedule=tuple((1.5, i) for i in range(10, 15)))
    assert r["alive"] == 20
    assert r["gap_after_failure"] > 3  # five neighbours gone: a gap of about six spacings
    assert r["respread_time"] < 1.0 and r["mean_error"] < 0.05


def test_message_buffer_matches_its_numpy_formulation():
    """The compiled buffer update against the array formulation it replaced, on random links."""
    from swarm_env.faults import MessageBuffer
    from swarm_env.parts import RingLinks

    rng = np.random.default_rng(0)
    e, n, dim, loss = 3, 9, 2, 0.4
    buf = MessageBuffer((e, n, 4), dim, loss)
    ref_rel, ref_c, ref_age = np.zeros((e, n, 4, dim)), np.zeros((e, n, 4)), np.zeros((e, n, 4))
    ref_source = np.full((e, n, 4), -1)
    rows = np.arange(e)[:, None, None]
    for step in range(40):
        positions = rng.normal(size=(e, n, dim))
        alive = rng.random((e, n)) > 0.2
        idx, mask = RingLinks().links(alive)
        sensed = rng.normal(size=(e, n))
        fresh = rng.random(e) < 0.1
        buf.update(np.random.default_rng(step), positions, idx, mask, sensed, fresh)
        rel = (positions[rows, idx] - positions[:, :, None, :]) * mask[..., None]
        c = sensed[rows, idx] * mask
        source = np.where(mask, idx, -1)
        arrived = (np.random.default_rng(step).random(c.shape) >= loss) | (source != ref_source) | fresh[:, None, None]
        ref_rel = np.where(arrived[..., None], rel, ref_rel)
        ref_c = np.where(arrived, c, ref_c)
        ref_age = np.where(arrived, 0.0, ref_age + 1.0)
        ref_source = source
        np.testing.assert_array_equal(buf.rel, ref_rel)
        np.testing.assert_array_equal(buf.c, ref_c)
        np.testing.assert_array_equal(buf.age, ref_age)
        np.testing.assert_array_equal(buf.source, ref_source)
    assert ref_age.max() >= 2  # messages were lost, several steps in a row


@pytest.mark.parametrize("scenario", ["paper_2d_swarm_lossy", "paper_3d_surface"])
def test_received_link_blocks_match_their_numpy_formulation(scenario):
    """The link blocks a lossy world observes are the buffer's values (zero for dead agents), as
    the array formulation the compiled pass replaced writes them."""
    w = World(make_config(scenario, message_loss=0.5, failure_rate=2.0, domain_radius=2.25), 3)
    w.reset(seed=2)
    rng = np.random.default_rng(1)
    for _ in range(30):
        w.step(rng.normal(0.0, 2.0, w.positions.shape))
        obs = w.observe()
        m, live = w.messages, w.alive[..., None]
        e, n = w.alive.shape
        np.testing.assert_array_equal(obs[..., w.layout["link_rel"]], (m.rel.reshape(e, n, -1) * live).astype(np.float32))
        np.testing.assert_array_equal(obs[..., w.layout["link_C"]], (m.c * live).astype(np.float32))
        np.testing.assert_array_equal(obs[..., w.layout["link_age"]], (m.age * live).astype(np.float32))
    assert not w.alive.all() and m.age.max() >= 2  # agents failed and messages were lost
