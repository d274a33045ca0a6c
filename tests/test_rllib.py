"""The RLlib path (agents/rllib_env.py, agents/rllib_train.py): the adapter against RLlib's own
checks and episode bookkeeping, and a local Ray run of two PPO iterations with its checkpoint.

Skipped when ray[rllib] is not installed (``pip install -e ".[rllib]"``).
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

from ray.rllib.env.multi_agent_env_runner import MultiAgentEnvRunner  # noqa: E402
from ray.rllib.utils.pre_checks.env import check_multiagent_environments  # noqa: E402

import swarm_env  # noqa: E402
from agents import rllib_train  # noqa: E402
from agents.rllib_env import ENV_NAME, BoundaryMultiAgentEnv  # noqa: E402
from swarm_env.vector import DEFAULT_ACTION_SCALE, decode_action, encode_observation  # noqa: E402
from swarm_env.world import World  # noqa: E402

SMALL = {"n_agents": 5, "max_cycles": 30}
# agent 3 fails at the 5th step (t = 0.05): removed mid-episode
FAILURE = {**SMALL, "failure_schedule": ((0.05, 3),)}
# 30 env-steps a batch: batches end mid-episode, after agent 3 has left (RLlib once crashed there)
TINY_HP = {"train_batch_size": 150, "minibatch_size": 50, "num_epochs": 1}


def make(frame=None, scenario="paper_2d_swarm", **overrides) -> BoundaryMultiAgentEnv:
    return BoundaryMultiAgentEnv({"scenario": scenario, "overrides": {**SMALL, **overrides}, "frame": frame})


def run_episode(env: BoundaryMultiAgentEnv, seed: int = 0, action=None):
    """Step ``env`` to its end with a constant action; return the list of step tuples."""
    obs, infos = env.reset(seed=seed)
    steps = []
    while True:
        a = {
            k: np.asarray(action if action is not None else env.action_spaces[k].low * 0, np.float32)
            for k in env.agents
        }
        out = env.step(a)
        steps.append((a, *out))
        if out[2]["__all__"] or out[3]["__all__"]:
            return obs, steps


# ---------------------------------------------------------------------------- the adapter
def test_registered_under_the_documented_name():
    """Importing agents.rllib_env registers the env; checked in a fresh process, since a Ray
    session started and shut down by an earlier test (the RLlib guide's example) takes the
    process's local registrations with it."""
    import subprocess
    import sys

    assert ENV_NAME == "swarm_env_boundary"
    code = (
        "import agents.rllib_env as m\n"
        "from ray.tune.registry import ENV_CREATOR, _global_registry\n"
        "assert _global_registry.contains(ENV_CREATOR, 'swarm_env_boundary')\n"
        "env = _global_registry.get(ENV_CREATOR, 'swarm_env_boundary')({'scenario': 'paper_2d_swarm', 'overrides': {'n_agents': 5}})\n"
        "from ray.rllib.env.multi_agent_env import MultiAgentEnv\n"
        "assert isinstance(env, m.BoundaryMultiAgentEnv) and isinstance(env, MultiAgentEnv)\n"
        "assert env.config.n_agents == 5\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]


@pytest.mark.parametrize("frame", [None, "world", "gradient"])
def test_spaces_are_per_agent_and_match_the_observations(frame):
    env = make(frame)
    pz = swarm_env.parallel_env("paper_2d_swarm", **SMALL)
    assert env.possible_agents == pz.possible_agents
    assert set(env.observation_spaces) == set(env.action_spaces) == set(env.possible_agents)
    for a in env.possible_agents:
        assert env.get_observation_space(a) is env.observation_spaces[a]
        assert env.get_action_space(a) is env.action_spaces[a]
    space, act = env.observation_spaces["agent_0"], env.action_spaces["agent_0"]
    if frame is None:
        assert space == pz.observation_space("agent_0") and act == pz.action_space("agent_0")
    else:
        assert act.shape == (2,) and np.all(act.low == -1) and np.all(act.high == 1)
    obs, infos = env.reset(seed=1)
    assert env.agents == env.possible_agents and set(obs) == set(infos) == set(env.agents)
    for o in obs.values():
        assert space.contains(o), (o.shape, o.dtype)


@pytest.mark.parametrize("frame", [None, "gradient"])
def test_rllib_checker_accepts_the_env(frame):
    check_multiagent_environments(make(frame))  # raises on any violation
    check_multiagent_environments(make(frame, scenario="paper_2d_swarm_failures", **FAILURE))


def test_step_returns_dicts_with_all_keys():
    env = make("gradient")
    obs, steps = run_episode(env)
    assert len(steps) == SMALL["max_cycles"]
    for i, (_, o, r, te, tr, inf) in enumerate(steps):
        assert isinstance(o, dict) and isinstance(r, dict) and isinstance(inf, dict)
        assert "__all__" in te and "__all__" in tr
        assert set(o) == set(r) == set(inf) == set(te) - {"__all__"} == set(tr) - {"__all__"}
        assert all(isinstance(v, float) for v in r.values())
        last = i == len(steps) - 1
        assert tr["__all__"] is last and te["__all__"] is False
        assert all(v is last for k, v in tr.items())
    assert env.agents == []


def test_removed_agent_gets_one_terminal_step_then_nothing():
    env = make(None, scenario="paper_2d_swarm_failures", **FAILURE)
    _, steps = run_episode(env)
    removed_at = [i for i, s in enumerate(steps) if s[3].get("agent_3")]
    assert removed_at == [4], removed_at
    _, o, r, te, tr, inf = steps[4]
    assert "agent_3" in o and "agent_3" in r and te["__all__"] is False and tr["agent_3"] is False
    assert inf["agent_3"]["failed"] is True
    assert not np.any(o["agent_3"]), "a removed agent senses nothing"
    for a, o, r, te, tr, inf in steps[5:]:
        for d in (a, o, r, te, tr, inf):
            assert "agent_3" not in d
        assert len(o) == 4
    assert steps[-1][4]["__all__"] is True and steps[-1][3]["__all__"] is False


def test_all_agents_removed_terminates_the_episode():
    every = tuple((0.05, i) for i in range(5))
    env = make(None, scenario="paper_2d_swarm_failures", n_agents=5, failure_schedule=every)
    _, steps = run_episode(env)
    assert len(steps) == 5
    _, o, r, te, tr, _ = steps[-1]
    assert te["__all__"] is True and tr["__all__"] is False and all(te[a] for a in o)
    assert env.agents == []


def test_rllib_episode_bookkeeping_of_a_removed_agent():
    """RLlib's own MultiAgentEpisode accepts the dicts, and agent 3's episode ends at its failure."""
    config = rllib_train.build_config(
        "paper_2d_swarm_failures", None, 1, 0, 0, hyperparams=TINY_HP, world_overrides=FAILURE
    )
    runner = MultiAgentEnvRunner(config=rllib_train.ppo_config(config))
    try:
        (episode,) = runner.sample(num_episodes=1)
    finally:
        runner.stop()
    assert episode.is_done and episode.env_t == SMALL["max_cycles"]
    lengths = {a: len(e) for a, e in episode.agent_episodes.items()}
    assert lengths == {"agent_0": 30, "agent_1": 30, "agent_2": 30, "agent_3": 5, "agent_4": 30}
    assert episode.agent_episodes["agent_3"].is_terminated
    assert all(episode.agent_episodes[a].is_truncated for a in ("agent_0", "agent_4"))
    assert {episode.module_for(a) for a in episode.agent_ids} == {rllib_train.POLICY_ID}


def test_gradient_frame_matches_the_sb3_encoding():
    """An action in the adapter is the SB3 path's action: the same world step as decoding it by hand."""
    env = make("gradient")
    pz = swarm_env.parallel_env("paper_2d_swarm", **SMALL)
    obs, _ = env.reset(seed=4)
    raw, _ = pz.reset(seed=4)
    stacked = np.stack([raw[a] for a in pz.agents])
    encoded, normal = encode_observation(stacked, pz.obs_layout, "gradient")
    np.testing.assert_allclose(np.stack([obs[a] for a in env.agents]), encoded)
    rng = np.random.default_rng(0)
    actions = {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents}
    velocity = decode_action(np.stack([actions[a] for a in pz.agents]), normal, DEFAULT_ACTION_SCALE)
    o1, r1, *_ = env.step(actions)
    o2, r2, *_ = pz.step({a: velocity[i] for i, a in enumerate(pz.agents)})
    np.testing.assert_allclose([r1[a] for a in r1], [r2[a] for a in r1])
    np.testing.assert_allclose(env.env.positions, pz.positions)


def test_bad_env_config_is_an_error():
    with pytest.raises(TypeError, match="unknown env_config"):
        BoundaryMultiAgentEnv({"scenario": "paper_2d_swarm", "n_agents": 5})
    with pytest.raises(ValueError, match="2D"):
        BoundaryMultiAgentEnv({"scenario": "paper_3d_surface", "frame": "gradient"})
    with pytest.raises(ValueError, match="frame"):
        BoundaryMultiAgentEnv({"frame": "polar"})


# ---------------------------------------------------------------------------- a local Ray run
@pytest.fixture(scope="module")
def local_ray():
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def run_dir(local_ray, tmp_path_factory):
    """Four PPO iterations of 150 agent-steps on the failure scenario, through ``swarm-env train --backend rllib``."""
    from agents.backends import train_main

    out = tmp_path_factory.mktemp("rllib")
    argv = [
        "--backend",
        "rllib",
        "--scenario",
        "paper_2d_swarm_failures",
        "--iterations",
        "4",
        "--num-env-runners",
        "0",
    ]
    argv += ["--seed", "3", "--out", str(out), "--eval-every", "250", "--eval-episodes", "2", "--eval-steps", "30"]
    argv += ["--quiet", "-o", "n_agents=5", "-o", "max_cycles=50", "-o", "failure_schedule=[[0.05, 3]]"]
    for k, v in TINY_HP.items():
        argv += ["--hp", f"{k}={v}"]
    assert train_main(argv) == 0
    return out


def test_training_writes_checkpoint_config_and_logs(run_dir):
    from agents import runs  # the task's defaults, shared by every backend

    config = json.loads((run_dir / "config.json").read_text())
    assert config["backend"] == "rllib" and config["seed"] == 3 and config["iterations"] == 4
    # the SB3 path's task: its frame and action scale, its world and evaluation overrides
    assert (
        config["env_kwargs"] == runs.default_env_kwargs("paper_2d_swarm", {})
        and config["env_kwargs"]["frame"] == "gradient"
    )
    extra = {"n_agents": 5, "max_cycles": 50, "failure_schedule": [[0.05, 3]]}
    assert config["world_overrides"] == json.loads(json.dumps({**runs.DEFAULT_WORLD_OVERRIDES, **extra}))
    assert config["eval_overrides"] == json.loads(json.dumps(runs.DEFAULT_EVAL_OVERRIDES))
    assert config["hyperparams"]["train_batch_size"] == 150
    assert config["finished"]["iterations"] == 4 and config["finished"]["steps"] >= 4 * 30 * 4
    assert np.isfinite(config["finished"]["final_evaluation"]["reward"])
    rows = list(csv.DictReader(open(run_dir / "progress.csv")))
    assert [int(r["iteration"]) for r in rows] == [1, 2, 3, 4]
    assert [int(r["env_steps"]) for r in rows] == [30, 60, 90, 120]
    # agent 3 leaves at the 5th step of every episode: fewer agent-steps than 5 per env-step
    assert 4 * 120 < int(rows[-1]["agent_steps"]) < 5 * 120
    evals = list(csv.DictReader(open(run_dir / "evaluations.csv")))
    assert len(evals) == 2 and {"mean_error", "coverage", "reward", "steps"} <= set(evals[0])
    assert int(evals[-1]["steps"]) == int(rows[-1]["agent_steps"])
    assert rllib_train.module_path(run_dir).is_dir()


def test_checkpoint_restores_and_computes_the_same_actions(run_dir):
    from ray.rllib.algorithms.algorithm import Algorithm

    policy = rllib_train.load_rllib_policy(run_dir)
    world = World(swarm_env.make_config("paper_2d_swarm", n_agents=5), num_envs=3)
    world.reset(seed=7)
    obs = world.observe()
    actions = policy.act_batch(obs)
    assert actions.shape == (3, 5, 2) and np.isfinite(actions).all() and np.abs(actions).max() > 0
    np.testing.assert_array_equal(policy.act_batch(obs), actions)  # deterministic
    algo = Algorithm.from_checkpoint(str(run_dir / rllib_train.CHECKPOINT_DIR))
    try:
        kwargs = json.loads((run_dir / "config.json").read_text())["env_kwargs"]
        restored = rllib_train.RLlibPolicy(algo.get_module(rllib_train.POLICY_ID), world.layout, **kwargs)
        np.testing.assert_allclose(restored.act_batch(obs), actions, rtol=1e-5, atol=1e-6)
        assert algo.iteration == 4
    finally:
        algo.stop()


def test_policy_loads_from_a_relative_path(run_dir, monkeypatch):
    """`swarm-env eval --policies rllib:runs/rllib` passes a relative directory; Ray's
    checkpoint reader takes a relative path for a URI without a scheme unless it is resolved."""
    monkeypatch.chdir(run_dir.parent)
    world = World(swarm_env.make_config("paper_2d_swarm", n_agents=5), num_envs=1)
    world.reset(seed=3)
    relative = rllib_train.load_rllib_policy(run_dir.name).act_batch(world.observe())
    np.testing.assert_array_equal(relative, rllib_train.load_rllib_policy(run_dir).act_batch(world.observe()))


def test_policy_refuses_observations_of_another_size_or_not_finite(run_dir):
    policy = rllib_train.load_rllib_policy(run_dir)
    world = World(swarm_env.make_config("paper_2d_swarm", n_agents=5), num_envs=1)
    world.reset(seed=3)
    obs = world.observe()
    with pytest.raises(ValueError, match=f"must end in size {obs.shape[-1]}"):
        policy.act_batch(obs[..., :-1])
    obs[0, 2, 1] = np.nan
    with pytest.raises(ValueError, match="finite.*index \\(0, 2, 1\\)"):
        policy.act_batch(obs)


def test_loaded_policy_acts_as_the_module_did_in_the_training_env(run_dir):
    """The world policy == the module's mean action on the adapter's observation, decoded by the adapter."""
    import torch
    from ray.rllib.core.columns import Columns

    policy = rllib_train.load_rllib_policy(run_dir)
    env = BoundaryMultiAgentEnv(rllib_train.env_config_of(json.loads((run_dir / "config.json").read_text())))
    obs, _ = env.reset(seed=11)
    features = torch.from_numpy(np.stack([obs[a] for a in env.agents]))
    with torch.no_grad():
        inputs = policy.module.forward_inference({Columns.OBS: features})[Columns.ACTION_DIST_INPUTS].numpy()
    mean = inputs[:, :2]  # a diagonal Gaussian: mean, then log std
    expected = env._decode({a: mean[i] for i, a in enumerate(env.agents)})
    world_obs = env.env.world.observe()[0]
    np.testing.assert_allclose(
        policy.act_batch(world_obs), np.stack([expected[a] for a in env.agents]), rtol=1e-5, atol=1e-6
    )


def test_loaded_policy_has_the_baselines_interface(run_dir):
    from agents.backends import make_any_policy
    from agents.evaluate import evaluate

    world = World(swarm_env.make_config("paper_2d_swarm", n_agents=5), num_envs=2)
    policy = make_any_policy(f"rllib:{run_dir}", world)
    assert isinstance(policy, rllib_train.RLlibPolicy)
    pz = swarm_env.parallel_env("paper_2d_swarm", **SMALL)
    obs, _ = pz.reset(seed=0)
    acts = policy(obs)
    assert set(acts) == set(obs) and all(a.shape == (2,) and a.dtype == np.float32 for a in acts.values())
    np.testing.assert_allclose(np.stack(list(acts.values())), policy.act_batch(np.stack(list(obs.values()))), rtol=1e-6)
    dead = np.zeros((1, pz.world.obs_size), np.float32)
    assert not policy.act_batch(dead).any(), "a dead agent gets zero velocity"
    rows = evaluate("paper_2d_swarm", ["random", f"rllib:{run_dir}"], episodes=2, steps=20, plots=False, **SMALL)
    assert [r["policy"] for r in rows] == ["random", f"rllib:{run_dir}"]
    assert np.isfinite(rows[1]["mean_error"])
