"""The SB3 VecEnv contract of swarm_env.vector.BoundaryVecEnv, and the SuperSuit path."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

import swarm_env
from swarm_env.vector import BoundaryVecEnv, decode_action, encode_observation, frame_layout
from swarm_env.world import InvalidActionError, World

E, N = 3, 6


def small(frame: str = "world", **overrides) -> BoundaryVecEnv:
    kwargs = {"n_agents": N, "max_cycles": 20, **overrides}
    return swarm_env.vector_env("paper_2d_swarm", num_envs=E, frame=frame, **kwargs)


def outward(env: BoundaryVecEnv, slots: np.ndarray) -> np.ndarray:
    """Actions that push the agents of ``slots`` radially out at full scale (world frame)."""
    pos = env.world.positions.reshape(-1, 2)
    a = np.zeros((env.num_envs, 2), dtype=np.float32)
    a[slots] = pos[slots] / np.linalg.norm(pos[slots], axis=-1, keepdims=True)
    return a


@pytest.mark.parametrize("frame", ["world", "gradient", "gradient_log"])
def test_shapes_spaces_and_layout(frame):
    env = small(frame)
    assert env.num_envs == E * N
    obs = env.reset()
    size = max(s.stop for s in env.obs_layout.values())
    assert obs.shape == (E * N, size) == (env.num_envs,) + env.observation_space.shape
    assert obs.dtype == np.float32
    assert env.action_space.shape == (2,) and env.action_space.low.min() == -1 and env.action_space.high.max() == 1
    obs, rewards, dones, infos = env.step(np.zeros((E * N, 2), dtype=np.float32))
    assert obs.shape == (E * N, size) and rewards.shape == (E * N,) and dones.shape == (E * N,)
    assert rewards.dtype == np.float32 and dones.dtype == bool
    assert isinstance(infos, list) and len(infos) == E * N and all(isinstance(i, dict) for i in infos)
    assert env.metrics()["mean_relative_error"].shape == (E,)


def test_world_frame_is_the_world_observation_and_reward():
    env = small(start_jitter=0.02)
    env.seed(5)
    obs = env.reset()
    world = World(env.config, num_envs=E)
    world.reset(seed=5)
    np.testing.assert_array_equal(obs, world.observe().reshape(E * N, -1))
    a = np.random.default_rng(0).uniform(-1, 1, (E * N, 2)).astype(np.float32)
    obs, rewards, _, _ = env.step(a)
    result = world.step(env.action_scale * a.reshape(E, N, 2).astype(np.float64))
    np.testing.assert_allclose(rewards, result.rewards.reshape(-1), rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(obs, world.observe().reshape(E * N, -1))


def test_truncation_autoresets_with_terminal_observation_and_timelimit_flag():
    env = small(max_cycles=4)
    env.reset()
    zeros = np.zeros((E * N, 2), dtype=np.float32)
    for _ in range(3):
        _, _, dones, infos = env.step(zeros)
        assert not dones.any() and not any("terminal_observation" in i for i in infos)
    before_last = env.world.positions.copy()
    obs, _, dones, infos = env.step(zeros)
    assert dones.all()
    assert all(i["TimeLimit.truncated"] is True for i in infos)
    # the terminal observation is the observation after the 4th step; obs is the next episode's
    probe = World(env.config, num_envs=E)
    probe.reset()
    probe.positions[:] = before_last
    probe.t[:] = 3 * env.config.dt
    probe.step(np.zeros((E, N, 2)))
    terminal = np.stack([i["terminal_observation"] for i in infos])
    np.testing.assert_allclose(terminal, probe.observe().reshape(E * N, -1), atol=1e-6)
    fresh = World(env.config, num_envs=E)
    fresh.reset()
    np.testing.assert_array_equal(obs, fresh.observe().reshape(E * N, -1))
    assert (env.world.steps == 0).all() and (env.world.t == 0).all()


def test_removed_agent_is_masked_until_its_env_ends():
    env = small(domain_radius=0.5, max_cycles=10)
    env.reset()
    slot = 1  # agent 1 of env 0
    leaving = outward(env, np.array([slot]))
    step, dones = 0, np.zeros(E * N, dtype=bool)
    while step < 9 and not dones[slot]:
        step += 1
        obs, rewards, dones, infos = env.step(leaving)
    assert step < 9, "the agent should have left the domain"
    info = infos[slot]
    assert info["TimeLimit.truncated"] is False
    np.testing.assert_array_equal(info["terminal_observation"], 0.0)
    assert rewards[slot] != 0.0
    assert dones.sum() == 1 and not env.slot_mask[slot] and env.slot_mask.sum() == E * N - 1
    # masked afterwards: zero observation and reward, not done, flagged
    while True:
        obs, rewards, dones, infos = env.step(np.zeros((E * N, 2), dtype=np.float32))
        step += 1
        if dones.any():
            break
        assert infos[slot] == {"masked": True}
        assert rewards[slot] == 0.0 and not obs[slot].any()
        assert all(not i for j, i in enumerate(infos) if j != slot)
    # the env's end closes the phantom episode without bootstrapping; living agents time out
    assert step == 10 and dones.all()
    assert infos[slot]["masked"] is True and infos[slot]["TimeLimit.truncated"] is False
    assert all(infos[j]["TimeLimit.truncated"] is True for j in range(E * N) if j != slot)
    assert env.slot_mask.all() and obs[slot].any()


def test_env_whose_agents_all_left_resets_in_the_same_step():
    env = small(domain_radius=0.45, max_cycles=50)
    env.reset()
    env0 = np.arange(N)
    for _ in range(10):
        obs, _, dones, infos = env.step(outward(env, env0[env.world.alive[0]]))
        if dones[env0].all():
            break
    assert dones[env0].all() and not dones[N:].any()
    assert env.world.steps[0] == 0 and env.world.steps[1] > 0
    assert obs[env0].any(axis=1).all()  # the new episode's observations
    # the ended episode's metrics are taken before the reset: nobody left alive, no error to
    # average; the fresh episode has all its agents back
    final = env.episode_metrics
    assert final["env_index"].tolist() == [0]
    assert final["alive"].tolist() == [0] and final["collisions"].tolist() == [0]
    assert np.isnan(final["mean_relative_error"][0]) and np.isinf(final["min_pair_distance"][0])
    now = env.metrics()
    assert now["alive"][0] == N and np.isfinite(now["mean_relative_error"][0])


def test_seeding_is_deterministic_and_applies_at_the_next_reset():
    def run(seed):
        env = small(start_jitter=0.05)
        assert env.seed(seed) == [seed] * env.num_envs
        first = env.reset()
        rng = np.random.default_rng(1)
        trace = [first]
        for _ in range(25):
            obs, rewards, dones, _ = env.step(rng.uniform(-1, 1, (E * N, 2)).astype(np.float32))
            trace += [obs, rewards, dones]
        return first, trace, env

    a, trace_a, env = run(7)
    b, trace_b, _ = run(7)
    c, _, _ = run(8)
    np.testing.assert_array_equal(a, b)
    for x, y in zip(trace_a, trace_b):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a, c)
    # without a pending seed, reset continues the generator
    assert not np.array_equal(env.reset(), a)
    for bad in (-1, 1.5, "7", True):
        with pytest.raises(ValueError, match="seed must be"):
            env.seed(bad)


def test_get_set_attr_env_method_and_is_wrapped():
    env = small()
    env.reset()
    assert env.get_attr("env_index") == [i // N for i in range(E * N)]
    assert env.get_attr("agent_index", [0, N + 2]) == [0, 2]
    assert env.get_attr("frame", 3) == ["world"]
    assert env.has_attr("obs_layout") and not env.has_attr("no_such_attribute")
    assert env.env_is_wrapped(VecMonitor) == [False] * (E * N)
    assert len(env.env_method("metrics", indices=[0, 1])) == 2
    # a reward weight changes the world's reward from the next step
    a = np.zeros((E * N, 2), dtype=np.float32)
    snap = env.world.snapshot()
    _, r1, _, _ = env.step(a)
    env.world.restore(snap)
    env.set_attr("w_error", 3.0)
    assert env.world.config.w_error == 3.0
    _, r3, _, _ = env.step(a)
    np.testing.assert_allclose(r3, 3.0 * r1, rtol=1e-5)
    with pytest.raises(ValueError, match="indices=None"):
        env.set_attr("w_error", 1.0, indices=[0])
    with pytest.raises(AttributeError, match="cannot change"):
        env.set_attr("n_agents", 3)
    for name, value in (("min_distance", -1.0), ("w_error", np.nan), ("start_jitter", "x")):
        kept = getattr(env.config, name)
        with pytest.raises((ValueError, TypeError), match=name):
            env.set_attr(name, value)
        assert getattr(env.config, name) == kept  # a refused value changes nothing
    env.set_attr("my_tag", "x")
    assert env.get_attr("my_tag", [0, 1]) == ["x", "x"]


def test_bad_actions_and_step_order():
    env = small()
    env.reset()
    with pytest.raises(RuntimeError, match="step_async"):
        env.step_wait()
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((E, 2), dtype=np.float32))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((E * N, 2), np.nan, dtype=np.float32))
    before = env.world.snapshot()
    for bad in (np.inf, -np.inf):  # not clipped to a full-speed command: an error naming the slot
        a = np.zeros((E * N, 2), dtype=np.float32)
        a[N + 3, 1] = bad
        with pytest.raises(InvalidActionError, match=rf"finite; slot {N + 3} \(env 1, agent 3\)"):
            env.step(a)
    for dtype in (bool, complex, str):
        with pytest.raises(InvalidActionError, match="real numbers"):
            env.step(np.zeros((E * N, 2), dtype=dtype))
    with pytest.raises(InvalidActionError, match="got None"):
        env.step(None)
    np.testing.assert_array_equal(env.world.positions, before["positions"])
    assert (env.world.steps == before["steps"]).all()
    with pytest.raises(ValueError, match="frame"):
        BoundaryVecEnv("paper_2d_swarm", num_envs=1, frame="polar")
    with pytest.raises(ValueError, match="2D"):
        BoundaryVecEnv("paper_3d_curve", num_envs=1, frame="gradient")


def test_gradient_frame_actions_move_along_normal_and_tangent():
    env = small("gradient", start_jitter=0.0)
    env.reset()
    th = np.linspace(0, 2 * np.pi, N, endpoint=False)
    env.world.positions[:] = 2.0 * np.stack([np.cos(th), np.sin(th)], axis=-1)  # on the circle
    env.world._sense()
    obs, normal = encode_observation(env.world.observe(), env.world.layout, "gradient")
    assert obs.shape[-1] == max(s.stop for s in frame_layout(env.world.layout, "gradient").values())
    np.testing.assert_allclose(obs[..., env.obs_layout["C_minus_C0"]], 0.0, atol=1e-6)
    tangent = env.world.sensing.sample.tangent
    along = decode_action(np.broadcast_to([0.0, 1.0], (E, N, 2)), normal, 5.0)
    np.testing.assert_allclose(np.sum(along * tangent, axis=-1), 5.0, rtol=1e-4)
    across = decode_action(np.broadcast_to([1.0, 0.0], (E, N, 2)), normal, 5.0)
    np.testing.assert_allclose(np.sum(across * tangent, axis=-1), 0.0, atol=1e-4)
    # a rotated swarm sees the same local observation up to the field: the frame follows grad
    env._observe()
    _, rewards, _, _ = env.step(np.tile(np.float32([0.0, 0.4]), (E * N, 1)))
    assert (env.world.sensing.relative_error < 0.01).all() and (rewards > 0).all()


@pytest.mark.parametrize("observe", ["full", "paper"])
def test_gradient_log_frame_adds_the_log_distance_and_works_on_the_paper_set(observe):
    """``gradient_log`` is the gradient frame plus ``distance_log = sign(d) log(1 + |d| / 1e-3)``
    of the distance estimate d; on ``observe="paper"`` (no grad_C0) the frame is built from grad C
    alone and ``d = (C - C0) / |grad C|``."""
    env = small("gradient_log", start_jitter=0.05, observe=observe)
    env.seed(3)
    obs = env.reset()
    lay = env.obs_layout
    assert ("grad_C0" in lay) == (observe == "full")
    world_obs = env.world.observe().reshape(E * N, -1)
    wl = env.world.layout
    g = world_obs[:, wl["grad_C"]] - (world_obs[:, wl["grad_C0"]] if observe == "full" else 0.0)
    d = (world_obs[:, wl["C"]] - world_obs[:, wl["C0"]])[:, 0] / np.linalg.norm(g, axis=-1)
    np.testing.assert_allclose(obs[:, lay["distance_estimate"]][:, 0], np.clip(d, -2, 2), rtol=1e-4)
    np.testing.assert_allclose(obs[:, lay["distance_log"]][:, 0], np.sign(d) * np.log1p(np.abs(np.clip(d, -2, 2)) / 1e-3),
                               rtol=1e-4)
    assert np.all(np.abs(obs[:, lay["distance_log"]]) > 5)  # the start ring is far inside the circle
    # without the log block it is the gradient frame exactly
    plain = small("gradient", start_jitter=0.05, observe=observe)
    plain.seed(3)
    plain_obs = plain.reset()
    for k in plain.obs_layout:
        np.testing.assert_array_equal(obs[:, lay[k]], plain_obs[:, plain.obs_layout[k]])


def test_gradient_frame_link_dc_is_the_neighbours_c_minus_the_agents_own():
    """``link_dC`` of the gradient frame: each linked agent's sensed C minus the agent's own,
    masked, at the reset and after steps."""
    env = small("gradient", start_jitter=0.05)
    env.seed(1)
    obs = env.reset()
    rng = np.random.default_rng(0)
    rows = np.arange(E)[:, None, None]
    for _ in range(3):
        s = env.world.sensing
        c = s.sensed_c
        expected = ((c[rows, s.link_idx] - c[..., None]) * s.link_mask).reshape(E * N, -1)
        np.testing.assert_allclose(obs[:, env.obs_layout["link_dC"]], expected, atol=1e-6)
        assert np.abs(expected).max() > 1e-3  # neighbours sense a different C
        obs, *_ = env.step(rng.uniform(-1, 1, (E * N, 2)).astype(np.float32))


def test_under_vecmonitor_and_vecnormalize():
    env = VecNormalize(VecMonitor(small(max_cycles=5)), gamma=0.99)
    obs = env.reset()
    assert obs.shape == (E * N, env.observation_space.shape[0])
    for _ in range(5):
        obs, rewards, dones, infos = env.step(np.zeros((E * N, 2), dtype=np.float32))
    assert dones.all()
    assert all("episode" in i and i["episode"]["l"] == 5 for i in infos)
    raw = env.get_original_obs()
    assert np.abs(obs).max() <= 10.0 and not np.array_equal(obs, raw)
    # VecNormalize normalised the terminal observation as well
    term = np.stack([i["terminal_observation"] for i in infos])
    assert np.abs(term).max() <= 10.0
    assert env.unwrapped.get_attr("frame", 0) == ["world"]


def test_ppo_trains_on_it_and_updates_its_policy():
    """A smoke test that PPO runs on the vec env (two rollouts, finished episodes with non-zero
    returns reported) and that its updates change the policy and value networks and leave them
    finite."""
    import torch
    from stable_baselines3 import PPO

    env = VecNormalize(VecMonitor(small("gradient", max_cycles=8)))
    model = PPO("MlpPolicy", env, n_steps=8, batch_size=48, n_epochs=1, seed=0, device="cpu")
    before = {k: v.clone() for k, v in model.policy.state_dict().items()}
    model.learn(2 * 8 * E * N)
    assert model.num_timesteps == 2 * 8 * E * N
    assert len(model.ep_info_buffer) > 0
    after = model.policy.state_dict()
    assert all(torch.isfinite(v).all() for v in after.values())
    for name in ("action_net.weight", "value_net.weight"):
        assert not torch.equal(before[name], after[name]), name
    returns = np.array([info["r"] for info in model.ep_info_buffer])  # VecMonitor's, unnormalised
    assert np.isfinite(returns).all() and np.abs(returns).max() > 0


def test_supersuit_path():
    ss = pytest.importorskip("supersuit")
    from swarm_env import parallel_env

    venv = ss.concat_vec_envs_v1(
        ss.pettingzoo_env_to_vec_env_v1(parallel_env("paper_2d_swarm", n_agents=N, max_cycles=4)),
        2,
        num_cpus=0,
        base_class="stable_baselines3",
    )
    assert venv.num_envs == 2 * N
    obs = venv.reset()
    assert obs.shape == (2 * N, venv.observation_space.shape[0])
    for _ in range(4):
        obs, rewards, dones, infos = venv.step(np.zeros((2 * N, 2), dtype=np.float32))
    assert dones.all() and all("terminal_observation" in i for i in infos)
    assert rewards.shape == (2 * N,)
    # removed agents need SuperSuit's black death: their slots stay, zeroed
    venv = ss.concat_vec_envs_v1(
        ss.pettingzoo_env_to_vec_env_v1(ss.black_death_v3(parallel_env("paper_2d_swarm", n_agents=N, max_cycles=30))),
        1,
        num_cpus=0,
        base_class="stable_baselines3",
    )
    venv.reset()
    push = np.zeros((N, 2), dtype=np.float32)
    push[0] = 50.0
    for _ in range(15):
        obs, rewards, dones, infos = venv.step(push)
    assert obs.shape == (N, venv.observation_space.shape[0])
    assert not obs[0].any() and obs[1:].any(axis=1).all()


def test_slots_with_nothing_to_report_share_a_read_only_empty_info():
    from swarm_env.vector import EMPTY_INFO

    env = swarm_env.vector_env("paper_2d_swarm", num_envs=2, max_cycles=20, action_scale=50.0)
    env.reset()
    _, _, dones, infos = env.step(np.zeros((env.num_envs, 2), np.float32))
    assert not dones.any()
    assert all(info is EMPTY_INFO for info in infos)
    assert infos[0].get("terminal_observation") is None and "masked" not in infos[0]
    with pytest.raises(TypeError, match="read-only"):
        infos[0]["episode"] = {}
    with pytest.raises(TypeError, match="read-only"):
        infos[0].update(x=1)
    copy = infos[0].copy()
    copy["x"] = 1  # a copy is a plain dict
    assert EMPTY_INFO == {} and type(copy) is dict
    # agent 0 of each env is pushed out of the domain (a dict of its own), then at max_cycles
    # every slot reports its end, agent 0's phantom slot flagged masked
    actions = np.zeros((env.num_envs, 2), np.float32)
    x = env.world.positions[:, 0]
    actions[::25] = x / np.linalg.norm(x, axis=1, keepdims=True)
    for _ in range(15):
        _, _, dones, infos = env.step(actions)
        if dones[0]:
            break
    assert dones[::25].all() and not dones[1:25].any()
    assert "terminal_observation" in infos[0] and infos[1] is EMPTY_INFO
    while not dones[1]:
        _, _, dones, infos = env.step(np.zeros((env.num_envs, 2), np.float32))
    assert dones.all()
    assert all(info is not EMPTY_INFO and "terminal_observation" in info for info in infos)
    assert any(info.get("masked") for info in infos)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int64])
def test_world_frame_actions_are_clipped_to_the_box_and_scaled(dtype):
    """decode_action in the world frame: clip(a, -1, 1) * scale, NaN passed on for the world to
    reject by name."""
    rng = np.random.default_rng(3)
    raw = (rng.normal(0.0, 2.0, (4, 6, 2)) * (10 if dtype is np.int64 else 1)).astype(dtype)
    got = decode_action(raw, None, 0.7)
    assert got.dtype == np.float64 and got.shape == raw.shape
    np.testing.assert_array_equal(got, np.clip(raw.astype(np.float64), -1.0, 1.0) * 0.7)
    if dtype is not np.int64:
        raw[1, 2, 0], raw[2, 3, 1], raw[3, 0, 0] = np.nan, np.inf, -np.inf
        got = decode_action(raw, None, 0.7)
        assert np.isnan(got[1, 2, 0]) and got[2, 3, 1] == np.inf and got[3, 0, 0] == -np.inf


def test_a_removed_agents_action_is_ignored_as_in_the_parallel_env():
    """The vector env's analogue of the parallel env's rule: a masked slot's action, even NaN,
    changes nothing and raises nothing; a living slot's NaN still raises."""
    kw = {"n_agents": 5, "domain_radius": 0.5, "max_cycles": 50}
    envs = [swarm_env.vector_env("paper_2d_swarm", num_envs=2, **kw) for _ in range(2)]
    for venv in envs:
        venv.seed(0)
        venv.reset()
        push = np.zeros((10, 2), np.float32)
        push[0] = [-1.0, 0.0]  # agent 0 of env 0 leaves at speed 5 (domain 0.5, start 0.4)
        for _ in range(3):
            venv.step(push)
        assert not venv.slot_mask[0] and venv.slot_mask[1:].all()
    garbage = np.zeros((10, 2), np.float32)
    garbage[0] = np.nan
    a, b = envs[0].step(garbage), envs[1].step(np.zeros((10, 2), np.float32))
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    garbage[1] = np.nan
    with pytest.raises(ValueError, match=r"slot 1 \(env 0, agent 1\)"):
        envs[0].step(garbage)


def test_a_removed_agents_action_is_ignored_in_the_central_view():
    from swarm_env.central import CentralEnv

    env = CentralEnv("paper_2d_swarm", n_agents=5, domain_radius=0.5)
    env.reset(seed=0)
    push = np.zeros(10)
    push[:2] = [-50.0, 0.0]
    env.step(push)
    assert not env.world.alive[0, 0]
    before = env.world.positions.copy()
    garbage = np.zeros(10)
    garbage[:2] = np.nan
    env.step(garbage)
    np.testing.assert_array_equal(env.world.positions[0, 1:], before[0, 1:])
    garbage[2] = np.nan
    with pytest.raises(ValueError, match="env 0, agent 1"):
        env.step(garbage)


def test_action_power_curves_each_component_and_keeps_the_bound():
    """``v_i = action_scale * sign(a_i) * abs(a_i) ** p``, each component clipped to [-1, 1] first."""
    a = np.array([[0.5, -0.25], [1.0, -2.0], [0.0, 0.1]])
    np.testing.assert_allclose(decode_action(a, None, 12.0, 2.0), [[3.0, -0.75], [12.0, -12.0], [0.0, 0.12]])
    np.testing.assert_allclose(decode_action(a, None, 12.0, 3.0)[0], [1.5, -0.1875])
    # in the local frame the curved components are those along n and t
    n = np.array([[0.0, 1.0]] * 3)
    np.testing.assert_allclose(decode_action(a, n, 12.0, 2.0)[0], [0.75, 3.0])


def test_action_power_moves_the_world_by_the_curved_velocity():
    env = small(start_jitter=0.02, action_power=2.0)
    env.seed(5)
    env.reset()
    world = World(env.config, num_envs=E)
    world.reset(seed=5)
    a = np.random.default_rng(1).uniform(-1, 1, (E * N, 2)).astype(np.float32)
    env.step(a)
    a64 = a.astype(np.float64).reshape(E, N, 2)
    world.step(env.action_scale * np.sign(a64) * a64**2)
    np.testing.assert_allclose(env.world.positions, world.positions, rtol=0, atol=1e-12)
    linear = World(env.config, num_envs=E)
    linear.reset(seed=5)
    linear.step(env.action_scale * a64)
    assert np.abs(linear.positions - env.world.positions).max() > 1e-3


@pytest.mark.parametrize("bad", [0.5, 0.0, float("nan"), float("inf"), "2", True, None])
def test_action_power_is_checked_by_name(bad):
    with pytest.raises(ValueError, match="action_power must be a real number of at least 1"):
        small(action_power=bad)
