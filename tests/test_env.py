"""World and ParallelEnv behaviour: kinematics, episodes, rewards, determinism, the central view."""

import subprocess
import sys

import gymnasium
import numpy as np
import pytest

import swarm_env
from swarm_env import World, make_config


def test_forward_euler_step_and_speed_clip():
    env = swarm_env.parallel_env("paper_2d_single", v_max=2.0, dt=0.01)
    env.reset(seed=0)
    x0 = env.positions.copy()
    env.step({"agent_0": np.array([1.0, -0.5])})
    np.testing.assert_allclose(env.positions - x0, [[0.01, -0.005]])
    _, _, _, _, info = env.step({"agent_0": np.array([30.0, 40.0])})  # |v| = 50 -> 2
    assert info["agent_0"]["speed_clipped"]
    np.testing.assert_allclose(np.linalg.norm(env.positions - x0 - [0.01, -0.005]), 0.02)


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
    code = (
        "import numpy as np, swarm_env\n"
        "e = swarm_env.parallel_env('random_field_2d', start_jitter=0.05)\n"
        "e.reset(seed=11)\n"
        "for _ in range(50): e.step({a: np.full(2, 0.5) for a in e.agents})\n"
        "print(repr(e.world.positions.sum()))\n"
    )
    runs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout for _ in range(2)}
    assert len(runs) == 1


def test_batched_world_envs_are_independent():
    cfg = make_config("random_field_2d")
    w = World(cfg, num_envs=4)
    w.reset(seed=5)
    assert not np.allclose(w.field.centres[0], w.field.centres[1])
    w1 = World(cfg, num_envs=4)
    w1.reset(seed=5)
    acts = np.random.default_rng(0).normal(size=(4, 25, 2))
    w.step(acts)
    w1.reset(seed=5)
    w1.step(acts)
    np.testing.assert_array_equal(w.positions, w1.positions)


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

    env = gymnasium.make("swarm_env/BoundaryCentral-v0", scenario=scenario, max_cycles=20)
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


def test_cli_scenarios_and_demo(tmp_path):
    from swarm_env.cli import main

    assert main(["scenarios"]) == 0
    out = tmp_path / "demo.png"
    assert main(["demo", "--policy", "random", "--steps", "6", "--frames", "3", "--out", str(out)]) == 0
    assert out.exists() and out.with_suffix(".gif").exists()
