"""World and ParallelEnv behaviour: kinematics, episodes, rewards, determinism, the central view."""

import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import swarm_env
from swarm_env import World, make_config


def test_forward_euler_step_and_speed_clip():
    """x <- x + dt v below the speed limit (unflagged), |v| cut to v_max above it (flagged)."""
    env = swarm_env.parallel_env("paper_2d_single", v_max=2.0, dt=0.01)
    env.reset(seed=0)
    x0 = env.positions.copy()
    _, _, _, _, info = env.step({"agent_0": np.array([1.0, -0.5])})
    np.testing.assert_allclose(env.positions - x0, [[0.01, -0.005]])
    assert not info["agent_0"]["speed_clipped"]
    # |v| = 1.5 lies between sqrt(v_max) and v_max: below the limit, so not clipped (a clip that
    # compared |v|^2 with v_max instead of v_max^2 would cut it to |v| = sqrt(2))
    x1 = env.positions.copy()
    _, _, _, _, info = env.step({"agent_0": np.array([0.9, 1.2])})
    assert not info["agent_0"]["speed_clipped"]
    np.testing.assert_allclose(env.positions - x1, [[0.009, 0.012]], rtol=1e-12)
    x2 = env.positions.copy()
    _, _, _, _, info = env.step({"agent_0": np.array([30.0, 40.0])})  # |v| = 50 -> 2
    assert info["agent_0"]["speed_clipped"]
    np.testing.assert_allclose(env.positions - x2, [[0.012, 0.016]], rtol=1e-12)  # 2 * (0.6, 0.8) * dt


def test_leaving_the_domain_terminates_that_agent_only():
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=4, domain_radius=0.5)
    env.reset(seed=0)
    acts = {a: np.zeros(2) for a in env.agents}
    acts["agent_2"] = 100 * env.positions[2]  # straight out
    _, _, term, trunc, _ = env.step(acts)
    assert term == {"agent_0": False, "agent_1": False, "agent_2": True, "agent_3": False}
    assert env.agents == ["agent_0", "agent_1", "agent_3"]
    assert env.positions.shape == (3, 2)
    # the ring re-links around the removed agent: agent 1's next is now agent 3
    assert env.world.sensing.link_idx[0, 1, 2] == 3


def test_truncation_after_max_cycles():
    env = swarm_env.parallel_env("paper_2d_sparsing", max_cycles=3)
    env.reset(seed=0)
    for step in range(3):
        _, _, _, trunc, _ = env.step({a: np.zeros(2) for a in env.agents})
        assert all(trunc.values()) == (step == 2)
    assert env.agents == []


def test_reward_is_the_weighted_sum_of_its_terms():
    env = swarm_env.parallel_env("paper_2d_swarm", w_error=2.0, w_progress=3.0, w_collision=5.0)
    env.reset(seed=0)
    _, rew, _, _, info = env.step({a: np.full(2, 0.3) for a in env.agents})
    for a in env.agents:
        i = info[a]
        assert rew[a] == pytest.approx(2 * i["reward_error"] + 3 * i["reward_progress"] + 5 * i["reward_collision"])
        assert i["reward_error"] == pytest.approx(-i["relative_error"])


@pytest.mark.parametrize("fused", [True, False])
def test_log_error_and_ramped_separation_terms(fused):
    """error_scale = s: error = -s log(1 + r / s); separation_distance = S > min_distance = m:
    collision = -(S - d) / (S - m) for m <= d < S, -1 below m, 0 beyond S (computed here by hand
    from the step's own relative errors and nearest distances)."""
    world = World(make_config("paper_2d_swarm", error_scale=1e-3, separation_distance=0.2, min_distance=0.05,
                              alive_bonus=0.3, w_progress=0.0), num_envs=2)
    world.fused = fused
    world.reset(seed=0)
    # the start ring of radius 0.4 has neighbours 0.1 apart, inside the separation ramp
    result = world.step(np.zeros((2, 25, 2)))
    r = world.sensing.relative_error
    np.testing.assert_allclose(result.terms["error"], -1e-3 * np.log1p(r / 1e-3), rtol=1e-12)
    d = world.sensing.prox_dist[..., 0]
    expected = np.where(d < 0.05, -1.0, np.where(d < 0.2, -(0.2 - d) / 0.15, 0.0))
    np.testing.assert_allclose(result.terms["collision"], expected, rtol=1e-12)
    assert np.all((d > 0.05) & (d < 0.2)) and np.all(result.terms["collision"] < 0)
    np.testing.assert_allclose(result.rewards, result.terms["error"] + result.terms["collision"] + 0.3, rtol=1e-12)


@pytest.mark.parametrize("fused", [True, False])
def test_separation_weight_scales_the_ramp_and_not_the_collision(fused):
    """separation_weight = k: collision = -k (S - d) / (S - m) on the ramp, still -1 below m. The
    start ring of radius 0.4 puts every agent 0.1 from its neighbours, on the ramp; one agent moved
    onto another is below m."""
    world = World(make_config("paper_2d_swarm", separation_distance=0.2, min_distance=0.05, separation_weight=0.25,
                              w_collision=4.0), num_envs=2)
    world.fused = fused
    world.reset(seed=0)
    start = world.positions.copy()
    start[:, 1] = start[:, 0] + 0.01
    world.reset(seed=0, positions=start)
    result = world.step(np.zeros((2, 25, 2)))
    d = world.sensing.prox_dist[..., 0]
    assert np.any(d < 0.05) and np.any((d > 0.05) & (d < 0.2))
    expected = np.where(d < 0.05, -1.0, np.where(d < 0.2, -0.25 * (0.2 - d) / 0.15, 0.0))
    np.testing.assert_allclose(result.terms["collision"], expected, rtol=1e-12)
    with pytest.raises(ValueError, match="separation_weight"):
        make_config("paper_2d_swarm", separation_weight=-0.5)


@pytest.mark.parametrize("fused", [True, False])
def test_peaked_progress_pays_most_at_progress_speed(fused):
    """At 0.5, 1.5 and 3 times progress_speed along the tangent the progress term is 0.5, 1 and
    1 (clipped); with progress_peak 0.5, 2 - 1.5 = 0.5 and 2 - 3 = -1."""
    got = {}
    for peak in (False, True):
        world = World(make_config("paper_2d_single", progress_peak=peak, progress_speed=1.0), num_envs=3)
        world.fused = fused
        world.reset(positions=np.array([[[2.0, 0.0]]] * 3))
        # at (2, 0) the direction of travel is -y; speeds 0.5, 1.5 and 3 times progress_speed
        result = world.step(np.array([[[0.0, -0.5]], [[0.0, -1.5]], [[0.0, -3.0]]]))
        got[peak] = result.terms["progress"][:, 0]
    np.testing.assert_allclose(got[False], [0.5, 1.0, 1.0], atol=0.02)
    np.testing.assert_allclose(got[True], [0.5, 0.5, -1.0], atol=0.02)


@pytest.mark.parametrize("bad", [{"separation_distance": 0.04}, {"separation_distance": 0.6}, {"error_scale": -1.0},
                                 {"progress_peak": 1}])
def test_bad_reward_shaping_is_refused(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        make_config("paper_2d_swarm", **bad)


@pytest.mark.parametrize("fused", [True, False])
def test_reward_weights_changed_on_a_running_world_act_from_the_next_step(fused):
    """The fused step keeps the config's parameters between steps: a change of the config (here
    an assignment to a reward weight and to v_max) must reach the very next step."""
    world = World(make_config("paper_2d_swarm"), num_envs=2)
    world.fused = fused
    world.reset(seed=0)
    actions = np.full((2, 25, 2), 30.0)
    first = world.step(actions)
    world.config.w_error, world.config.v_max = 4.0, 1.0
    before = world.positions.copy()
    second = world.step(actions)
    np.testing.assert_allclose(second.rewards, 4 * second.terms["error"] + 0.05 * second.terms["progress"]
                               + second.terms["collision"], rtol=1e-12)
    assert not np.allclose(first.rewards, second.rewards)
    np.testing.assert_allclose(np.linalg.norm(world.positions - before, axis=-1), world.config.dt * 1.0, rtol=1e-12)


def test_relative_error_on_the_circle():
    env = swarm_env.parallel_env("paper_2d_single")
    env.reset(options={"start_positions": [[0.0, 2.2]]})
    _, _, _, _, info = env.step({"agent_0": np.zeros(2)})
    assert info["agent_0"]["relative_error"] == pytest.approx(0.1)
    assert info["agent_0"]["distance_to_boundary"] == pytest.approx(0.2)


def test_progress_counts_only_near_the_boundary_and_along_the_tangent():
    env = swarm_env.parallel_env("paper_2d_single", progress_speed=2.0, progress_band=0.05)
    env.reset(options={"start_positions": [[2.0, 0.0]]})
    # at (2, 0) the paper's direction of travel is clockwise: -y
    _, _, _, _, info = env.step({"agent_0": np.array([0.0, -2.0])})
    assert info["agent_0"]["reward_progress"] == pytest.approx(1.0, abs=0.02)
    env.reset(options={"start_positions": [[1.0, 0.0]]})
    _, _, _, _, info = env.step({"agent_0": np.array([0.0, -2.0])})
    assert info["agent_0"]["reward_progress"] == 0.0


@pytest.mark.parametrize("start", [[2.0, 0.0], [0.0, 2.0], [-np.sqrt(2.0), -np.sqrt(2.0)]])
def test_progress_is_negative_against_the_tangent_and_clipped_at_minus_one(start):
    """Travelling backwards along the boundary costs: -1 at progress_speed, -1 (clipped) faster,
    -0.5 at half of it; +1 the other way (rewards.py: clip(v_t / progress_speed, -1, 1) * gate)."""
    env = swarm_env.parallel_env("paper_2d_single", progress_speed=2.0, progress_band=0.05)
    x = np.array(start)
    clockwise = np.array([x[1], -x[0]]) / np.linalg.norm(x)  # the tangent's direction on the circle
    for speed, expected in ((2.0, 1.0), (-2.0, -1.0), (-6.0, -1.0), (-1.0, -0.5)):
        env.reset(options={"start_positions": [start]})
        np.testing.assert_allclose(env.world.sensing.sample.tangent[0, 0], clockwise, atol=1e-9)
        _, _, _, _, info = env.step({"agent_0": speed * clockwise})
        assert info["agent_0"]["reward_progress"] == pytest.approx(expected, abs=0.02), speed


def test_collision_term_and_metrics():
    env = swarm_env.parallel_env("paper_2d_sparsing", min_distance=0.06)
    env.reset(seed=0)  # starts 0.05 apart
    _, _, _, _, info = env.step({a: np.zeros(2) for a in env.agents})
    assert all(info[a]["reward_collision"] == -1.0 for a in env.agents)
    m = env.metrics()
    assert m["min_pair_distance"] == pytest.approx(0.05)
    assert m["collisions"] == 4


def test_coverage_of_agents_spread_on_the_circle():
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=10)
    angles = 2 * np.pi * np.arange(10) / 10 + 0.1
    env.reset(options={"start_positions": 2 * np.stack([np.cos(angles), np.sin(angles)], -1)})
    assert env.metrics()["coverage"] == pytest.approx(1.0)
    env.reset(options={"start_positions": np.tile(2 * np.array([[np.cos(0.3), np.sin(0.3)]]), (10, 1)) + 0.001 * np.arange(10)[:, None]})
    assert env.metrics()["coverage"] == pytest.approx(0.1)


def _trajectory(scenario, seed, steps=200, **kw):
    env = swarm_env.parallel_env(scenario, start_jitter=0.05, **kw)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(steps):
        if not env.agents:
            break
        env.step({a: rng.uniform(-1, 1, env.config.dim) for a in env.agents})
        out.append(env.world.positions.copy())
    return np.array(out)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "random_field_2d", "paper_3d_curve"])
def test_same_seed_same_trajectory(scenario):
    a, b = _trajectory(scenario, 3), _trajectory(scenario, 3)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, _trajectory(scenario, 4))


def test_same_trajectory_across_processes():
    """Two fresh interpreters print the same trajectory for seed 11; a different seed or
    different actions print a different one (so the output does depend on them)."""
    code = (
        "import numpy as np, swarm_env\n"
        "def run(seed, speed):\n"
        "    e = swarm_env.parallel_env('random_field_2d', start_jitter=0.05)\n"
        "    obs, _ = e.reset(seed=seed)\n"
        "    for _ in range(50): obs, *_ = e.step({a: np.full(2, speed) for a in e.agents})\n"
        "    return repr((e.world.positions.sum(), float(sum(o.sum() for o in obs.values()))))\n"
        "print(run(11, 0.5)); print(run(12, 0.5)); print(run(11, 0.6))\n"
    )
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)}
    assert len(runs) == 1
    same, other_seed, other_actions = runs.pop().splitlines()
    assert other_seed != same and other_actions != same


def test_batched_world_envs_are_independent():
    """Changing the actions of env 2 changes env 2 only: the other envs' positions, observations
    and rewards are those of a run where env 2 had the original actions."""
    cfg = make_config("random_field_2d", start_jitter=0.05)
    w = World(cfg, num_envs=4)
    w.reset(seed=5)
    assert not np.allclose(w.field.centres[0], w.field.centres[1])
    w1 = World(cfg, num_envs=4)
    w1.reset(seed=5)
    rng = np.random.default_rng(0)
    others = [0, 1, 3]
    for _ in range(10):
        acts = rng.normal(size=(4, 25, 2))
        changed = acts.copy()
        changed[2] = rng.normal(size=(25, 2))
        r = w.step(acts)
        r1 = w1.step(changed)
        np.testing.assert_array_equal(w.positions[others], w1.positions[others])
        np.testing.assert_array_equal(w.observe()[others], w1.observe()[others])
        np.testing.assert_array_equal(r.rewards[others], r1.rewards[others])
    assert np.abs(w.positions[2] - w1.positions[2]).min() > 0  # env 2 itself did change


def test_partial_reset_touches_only_those_envs():
    w = World(make_config("paper_2d_swarm"), num_envs=3)
    w.reset(seed=0)
    w.step(np.ones((3, 25, 2)))
    before = w.positions.copy()
    w.reset(envs=np.array([1]))
    np.testing.assert_array_equal(w.positions[[0, 2]], before[[0, 2]])
    assert w.steps.tolist() == [1, 0, 1]


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_3d_curve"])
def test_central_view_passes_gymnasium_and_sb3_checkers(scenario):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gymnasium.make("swarm_env/BoundaryCentral-v3", scenario=scenario, max_cycles=20)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)


def test_obs_layout_slices_read_the_right_values():
    env = swarm_env.parallel_env("paper_2d_swarm")
    obs, _ = env.reset(seed=0)
    lay = env.obs_layout
    s = env.world.sensing
    np.testing.assert_allclose(obs["agent_3"][lay["C"]], s.c[0, 3], rtol=1e-6)
    np.testing.assert_allclose(obs["agent_3"][lay["grad_C0"]], s.sample.level_grad[0, 3], rtol=1e-5)
    rel = obs["agent_3"][lay["link_rel"]].reshape(4, 2)
    pos = env.world.positions[0]
    np.testing.assert_allclose(rel[2], pos[4] - pos[3], atol=1e-6)  # i+1
    np.testing.assert_allclose(rel[0], pos[1] - pos[3], atol=1e-6)  # i-2
    assert set(lay) >= {"C", "grad_C", "C0", "grad_C0", "link_rel", "link_C", "link_mask", "proximity_rel", "proximity_mask"}


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_2d_swarm_noisy", "paper_3d_surface"])
def test_link_c_is_the_linked_agents_sensed_c(scenario):
    """Each link slot's ``link_C`` is the sensed C of the agent at the other end (zero where the
    link is dead), at the reset and after steps, also after agents were removed and the ring closed."""
    env = swarm_env.parallel_env(scenario, failure_schedule=((0.02, 1), (0.03, 5)))
    obs, _ = env.reset(seed=0)
    lay = env.obs_layout
    rng = np.random.default_rng(0)
    for _ in range(4):
        s = env.world.sensing
        idx = [int(a.split("_")[1]) for a in env.agents]
        seen = np.stack([obs[a][lay["link_C"]] for a in env.agents])
        expected = (s.sensed_c[0][s.link_idx[0]] * s.link_mask[0])[idx]
        np.testing.assert_allclose(seen, expected, rtol=1e-6, atol=1e-7)
        own = np.stack([obs[a][lay["C"]] for a in env.agents])
        assert np.abs(seen - own).max() > 1e-3, "neighbours' C must differ from the agent's own somewhere"
        obs, *_ = env.step({a: rng.uniform(-1, 1, env.config.dim) for a in env.agents})
    assert not env.world.alive[0, [1, 5]].any() and env.world.sensing.link_mask[0].any()


def test_cli_scenarios_and_demo(tmp_path):
    from swarm_cli import main

    assert main(["scenarios"]) == 0
    out = tmp_path / "demo.png"
    assert main(["demo", "--policy", "random", "--steps", "6", "--frames", "3", "--out", str(out)]) == 0
    assert out.exists() and out.with_suffix(".gif").exists()


INFO_TYPES = {
    "relative_error": float,
    "distance_to_boundary": float,
    "reward_error": float,
    "reward_progress": float,
    "reward_collision": float,
    "speed_clipped": bool,
    "failed": bool,
}


@pytest.mark.parametrize("scenario", swarm_env.list_scenarios())
def test_infos_have_the_same_keys_on_reset_and_step(scenario):
    """Every agent's info holds the same keys, of the same types, on reset and after each step,
    removals included (TorchRL's PettingZooWrapper builds its info spec from the reset); on reset
    the reward terms are 0 and the flags False."""
    probe = swarm_env.parallel_env(scenario)
    probe.reset(seed=0)
    # a domain just wider than the start: random velocities take agents out of it
    radius = 1.05 * float(np.linalg.norm(probe.positions, axis=1).max())
    env = swarm_env.parallel_env(scenario, max_cycles=60, domain_radius=radius)
    _, infos = env.reset(seed=0)
    assert infos.keys() == set(env.agents)
    for info in infos.values():
        assert {k: type(v) for k, v in info.items()} == INFO_TYPES
        assert info["reward_error"] == info["reward_progress"] == info["reward_collision"] == 0.0
        assert info["speed_clipped"] is False and info["failed"] is False
    rng = np.random.default_rng(0)
    removed = 0
    while env.agents:
        acting = list(env.agents)
        _, _, term, _, infos = env.step({a: rng.normal(0, env.config.v_max, env.config.dim) for a in acting})
        removed += sum(term.values())
        assert infos.keys() == set(acting)
        for info in infos.values():
            assert {k: type(v) for k, v in info.items()} == INFO_TYPES
    assert removed > 0  # the radius is small enough that some agents leave
