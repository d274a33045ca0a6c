"""The native TorchRL env (swarm_env/torchrl_batched.py): TorchRL's own spec check on every scenario,
the numbers against the world and the SB3 vector env, partial resets, removals, bad input, and a
collector with TorchRL's transforms.

Skipped when TorchRL is not installed (``pip install -e ".[benchmarl]"``).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("torchrl")

import torch  # noqa: E402
from torchrl.collectors import SyncDataCollector  # noqa: E402
from torchrl.envs import Compose, RewardSum, StepCounter, TransformedEnv  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import swarm_env  # noqa: E402
from swarm_env import InvalidActionError, World, make_config  # noqa: E402
from swarm_env.torchrl_batched import BoundaryTorchRLEnv  # noqa: E402


def _act(env: BoundaryTorchRLEnv, td, value) -> None:
    td.set(("agents", "action"), torch.as_tensor(value, dtype=torch.float32).expand(env.action_spec[("agents", "action")].shape).clone())


@pytest.mark.parametrize("scenario", swarm_env.list_scenarios())
def test_check_env_specs_on_every_scenario(scenario):
    env = swarm_env.torchrl_env(scenario, num_envs=3, max_cycles=20)
    check_env_specs(env, seed=0)
    cfg = make_config(scenario)
    e, n, d = 3, cfg.n_agents, World(cfg).obs_size
    td = env.rollout(25, break_when_any_done=False)  # random actions: agents leave, envs reset
    assert td["next", "agents", "observation"].shape == (e, 25, n, d)
    assert td["next", "agents", "reward"].shape == (e, 25, n, 1)
    for key in ("done", "terminated", "truncated"):
        assert td["next", "agents", key].shape == (e, 25, n, 1)
        assert td["next", key].shape == (e, 25, 1)
    assert td["next", "state"].shape == (e, 25, n * (cfg.dim + 1) + 1)
    assert env.group_map == {"agents": [f"agent_{i}" for i in range(n)]}


def test_the_numbers_are_the_worlds():
    """Observations, rewards, state and flags are the world's under the same actions, bit for bit."""
    kw = {"n_agents": 6, "domain_radius": 0.6, "max_cycles": 12}
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=4, **kw)
    world = World(make_config("paper_2d_swarm", **kw), 4)
    env.set_seed(3)
    world.reset(seed=3)
    td = env.reset()
    np.testing.assert_array_equal(td["agents", "observation"].numpy(), world.observe())
    rng = np.random.default_rng(0)
    for _ in range(12):
        a = rng.normal(0, 20, (4, 6, 2)).astype(np.float32)
        _act(env, td, a)
        out = env.step(td)["next"]
        was_alive = world.alive.copy()
        r = world.step(a.astype(np.float64))
        np.testing.assert_array_equal(out["agents", "observation"].numpy(), world.observe())
        np.testing.assert_array_equal(out["agents", "reward"].numpy()[..., 0], np.where(was_alive, r.rewards, 0).astype(np.float32))
        np.testing.assert_array_equal(out["agents", "mask"].numpy(), world.alive)
        np.testing.assert_array_equal(out["agents", "terminated"].numpy()[..., 0], ~world.alive)
        np.testing.assert_array_equal(out["state"].numpy(), world.state())
        np.testing.assert_array_equal(out["truncated"].numpy()[:, 0], r.truncated)
        td = out
    assert out["truncated"].all() and (~world.alive).any()


def test_gradient_frame_matches_the_vector_env():
    """With ``frame="gradient"`` and an ``action_scale`` the env sees and acts as the SB3 vector
    env (the harness's training setup) does."""
    kw = {"n_agents": 5, "max_cycles": 50}
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=2, frame="gradient", action_scale=8.0, **kw)
    venv = swarm_env.vector_env("paper_2d_swarm", num_envs=2, frame="gradient", action_scale=8.0, **kw)
    env.set_seed(1)
    venv.seed(1)
    td, obs = env.reset(), venv.reset()
    assert env.action_spec[("agents", "action")].space.high.max() == 1.0
    rng = np.random.default_rng(1)
    for _ in range(10):
        np.testing.assert_array_equal(td["agents", "observation"].numpy().reshape(10, -1), obs)
        a = rng.uniform(-1, 1, (2, 5, 2)).astype(np.float32)
        _act(env, td, a)
        td = env.step(td)["next"]
        obs, rew, _, _ = venv.step(a.reshape(10, 2))
        np.testing.assert_array_equal(td["agents", "reward"].numpy().reshape(-1), rew)


def test_partial_reset_resets_only_the_flagged_envs():
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=3, n_agents=5, max_cycles=100)
    td = env.reset()
    _act(env, td, 1.0)
    for _ in range(4):
        td = env.step(td)["next"]
        _act(env, td, 1.0)
    state = td["state"].clone()
    td.set("_reset", torch.tensor([[False], [True], [False]]))
    out = env.reset(td)
    np.testing.assert_array_equal(out["state"][[0, 2]].numpy(), state[[0, 2]].numpy())  # untouched
    assert out["state"][1, -1] == 0.0 and state[1, -1] > 0  # env 1's clock is back at 0
    assert env.world.steps.tolist() == [4, 0, 4]


def test_step_and_maybe_reset_resets_done_envs_the_torchrl_way():
    """TorchRL's ``step_and_maybe_reset`` (what rollouts and collectors call) resets exactly the
    envs that finished: env 1 ends at max_cycles 3 and starts again; env 0, whose agents all left
    at the first step, is reset after it."""
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=2, n_agents=5, max_cycles=3, domain_radius=0.45)
    td = env.reset()
    clocks, truncated, terminated = [], [], []
    for k in range(7):
        a = np.zeros((2, 5, 2), np.float32)
        if k == 0:  # env 0: everyone flies outwards at v_max and leaves (start radius 0.4)
            p = env.world.positions[0]
            a[0] = 50.0 * p / np.linalg.norm(p, axis=1, keepdims=True)
        _act(env, td, a)
        out, td = env.step_and_maybe_reset(td)
        clocks.append(env.world.steps.tolist())
        truncated.append(out["next", "truncated"][:, 0].tolist())
        terminated.append(out["next", "terminated"][:, 0].tolist())
    assert [c[1] for c in clocks] == [1, 2, 0, 1, 2, 0, 1]  # reset right after the 3rd step
    assert [c[0] for c in clocks] == [0, 1, 2, 0, 1, 2, 0]
    assert [t[1] for t in truncated] == [False, False, True] * 2 + [False]
    assert terminated[0] == [True, False]


def test_removed_agents_are_masked_and_the_env_ends_when_all_are_gone():
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=2, n_agents=4, domain_radius=0.45)
    td = env.reset()
    a = np.zeros((2, 4, 2), np.float32)
    a[0, 1] = [-50, 0]  # env 0: agent 1 leaves (start radius 0.4, dt 0.01: one step of 0.5)
    p = env.world.positions[1]
    a[1] = 50.0 * p / np.linalg.norm(p, axis=1, keepdims=True)  # env 1: everyone flies out
    _act(env, td, a)
    out = env.step(td)["next"]
    assert out["agents", "mask"].tolist() == [[True, False, True, True], [False] * 4]
    assert out["done"][:, 0].tolist() == [False, True] and out["terminated"][:, 0].tolist() == [False, True]
    # the next step: the removed agent's action (NaN) is ignored, its reward 0, it stays terminated
    a[0, 1] = np.nan
    out.set("_reset", torch.tensor([[False], [True]]))
    td = env.reset(out)
    _act(env, td, a * 0 + np.where(np.isnan(a), np.nan, 0))
    nxt = env.step(td)["next"]
    assert nxt["agents", "reward"][0, 1, 0] == 0 and nxt["agents", "terminated"][0, 1, 0]
    assert (nxt["agents", "observation"][0, 1] == 0).all()
    assert nxt["agents", "mask"][1].all()  # env 1 was reset


def test_bad_input_raises_and_changes_nothing():
    env = swarm_env.torchrl_env("paper_2d_swarm", num_envs=2, n_agents=4)
    td = env.reset()
    before = env.world.positions.copy()
    a = np.zeros((2, 4, 2), np.float32)
    a[1, 2, 0] = np.nan
    _act(env, td, a)
    with pytest.raises(InvalidActionError, match=r"env 1, agent 2"):
        env.step(td)
    np.testing.assert_array_equal(env.world.positions, before)
    for kwargs, match in [
        ({"frame": "polar"}, "frame must be one of"),
        ({"frame": "gradient"}, "needs an action_scale"),
        ({"action_scale": -1.0}, "action_scale must be None or a positive number"),
        ({"action_scale": True}, "action_scale must be None or a positive number"),
        ({"num_envs": 0}, "num_envs must be a positive int"),
        ({"n_agnets": 3}, "unknown keyword.*n_agents"),
    ]:
        with pytest.raises((ValueError, TypeError), match=match):
            swarm_env.torchrl_env("paper_2d_swarm", **{"num_envs": 2, **kwargs})
    with pytest.raises(ValueError, match="needs a 2D scenario"):
        swarm_env.torchrl_env("paper_3d_surface", frame="gradient", action_scale=8.0)


def test_same_seed_same_episodes():
    def run(seed):
        env = swarm_env.torchrl_env("paper_2d_swarm_failures", num_envs=2, start_jitter=0.1, max_cycles=30)
        env.set_seed(seed)
        torch.manual_seed(0)
        return env.rollout(30, break_when_any_done=False)["next", "state"]

    assert torch.equal(run(5), run(5)) and not torch.equal(run(5), run(6))


def test_collector_with_reward_sum_and_step_counter():
    """A SyncDataCollector over the env inside RewardSum and StepCounter: frames in batches of
    E x T, episode returns summed per agent and reset with the env, steps counted per env."""
    base = swarm_env.torchrl_env("paper_2d_swarm", num_envs=4, n_agents=5, max_cycles=6)
    env = TransformedEnv(
        base,
        Compose(
            StepCounter(),
            RewardSum(in_keys=[("agents", "reward")], out_keys=[("agents", "episode_reward")], reset_keys=["_reset"]),
        ),
    )
    check_env_specs(env, seed=0)
    collector = SyncDataCollector(env, policy=None, frames_per_batch=40, total_frames=80)
    batches = list(collector)
    collector.shutdown()
    assert len(batches) == 2 and batches[0].shape == (4, 10)
    b = batches[0]
    counts = b["next", "step_count"][..., 0]
    assert counts[0].tolist() == [1, 2, 3, 4, 5, 6, 1, 2, 3, 4]  # max_cycles 6, then a reset
    ret = b["next", "agents", "episode_reward"][..., 0]
    rew = b["next", "agents", "reward"][..., 0]
    torch.testing.assert_close(ret[:, 5], rew[:, :6].sum(1))  # the return at the episode's end
    torch.testing.assert_close(ret[:, 6], rew[:, 6])  # and a fresh one after the reset
