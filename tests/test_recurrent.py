"""The recurrent policy (``swarm-env train --algo recurrent_ppo``, sb3-contrib's ``RecurrentPPO``):
it trains, exports as weights + JSON, and the loaded policy carries its LSTM state through an
episode and forgets it at ``reset``; without sb3-contrib it is refused by name."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from agents import train as train_mod
from agents.backends import make_any_policy
from swarm_env.scenarios import make_config
from swarm_env.world import World

TINY = {"n_steps": 16, "batch_size": 80, "n_epochs": 1, "encoder": "deepsets", "lstm_hidden_size": 8}


@pytest.fixture(scope="module")
def recurrent_run(tmp_path_factory):
    pytest.importorskip("sb3_contrib")
    out = tmp_path_factory.mktemp("recurrent")
    train_mod.train("paper_2d_swarm", algo="recurrent_ppo", total_steps=320, num_envs=1, seed=0, out=out,
                    hyperparams=TINY, env_kwargs={"frame": "gradient_log", "action_scale": 12.0},
                    eval_every=10**9, eval_episodes=1, eval_steps=5, progress_bar=False, n_agents=10)
    return out


def _observations(steps: int) -> tuple[World, list[np.ndarray]]:
    """A world of 10 agents and its observations under a fixed, policy-free motion."""
    world = World(make_config("paper_2d_swarm", n_agents=10), num_envs=2)
    world.reset(seed=4)
    obs = [world.observe()]
    for _ in range(steps - 1):
        world.step(np.full((2, 10, 2), 0.3))
        obs.append(world.observe())
    return world, obs


def test_the_exported_recurrent_policy_acts_as_the_trained_model_step_by_step(recurrent_run):
    """``ppo:DIR`` of a recurrent run loads from ``policy.json`` + safetensors; over three steps its
    actions equal those of the run's own ``RecurrentPPO`` with its state threaded by hand."""
    from sb3_contrib import RecurrentPPO

    from swarm_env.frames import decode_action, encode_observation

    meta = json.loads((recurrent_run / "policy.json").read_text())
    assert meta["policy_class"] == "RecurrentActorCriticPolicy" and meta["algo"] == "recurrent_ppo"
    world, obs = _observations(3)
    policy = make_any_policy(f"ppo:{recurrent_run}", world)
    assert policy.recurrent
    model = RecurrentPPO.load(recurrent_run / "model.zip", device="cpu")
    state, start = None, np.ones(20, dtype=bool)
    for o in obs:
        alive = np.any(o != 0, axis=-1)
        features, normal = encode_observation(o, world.layout, "gradient_log", alive)
        raw, state = model.predict(features.reshape(20, -1).astype(np.float32), state=state, episode_start=start,
                                   deterministic=True)
        start = np.zeros(20, dtype=bool)
        expected = decode_action(raw.reshape(2, 10, 2), normal, 12.0, 1.0) * alive[..., None]
        np.testing.assert_array_equal(policy.act_batch(o), expected)


def test_the_recurrent_policy_remembers_within_an_episode_and_forgets_at_reset(recurrent_run):
    world, obs = _observations(3)
    policy = make_any_policy(f"ppo:{recurrent_run}", world)
    first = policy.act_batch(obs[0])
    policy.act_batch(obs[1])
    after_two = policy.act_batch(obs[0])  # the same observation, after two steps of memory
    assert not np.array_equal(after_two, first)
    policy.reset()
    np.testing.assert_array_equal(policy.act_batch(obs[0]), first)
    with pytest.raises(ValueError, match="same agents all episode.*reset"):
        policy.act_batch(obs[0][:1])  # one world of the two: not the agents whose state it holds


def test_recurrent_ppo_takes_only_a_local_critic():
    pytest.importorskip("sb3_contrib")
    with pytest.raises(ValueError, match="recurrent_ppo' takes critic 'local'"):
        train_mod.build_config("paper_2d_swarm", "recurrent_ppo", 1000, 1, 0, {}, {"critic": "central"}, None,
                               10**9, 1, 10**9, 1)
    with pytest.raises(ValueError, match="lstm_hidden_size must be a positive int"):
        train_mod.build_config("paper_2d_swarm", "recurrent_ppo", 1000, 1, 0, {}, {"lstm_hidden_size": 0}, None,
                               10**9, 1, 10**9, 1)


def test_without_sb3_contrib_the_recurrent_algo_and_policy_name_the_extra(monkeypatch, capsys, recurrent_run):
    from agents.safe_policy import UnsafePolicyError, load_network

    for name in [m for m in sys.modules if m.split(".")[0] == "sb3_contrib"] or ["sb3_contrib"]:
        monkeypatch.setitem(sys.modules, name, None)  # as if it were not installed
    with pytest.raises(ImportError, match=r"swarm-env\[recurrent\]"):
        train_mod.build_config("paper_2d_swarm", "recurrent_ppo", 1000, 1, 0, {}, None, None, 10**9, 1, 10**9, 1)
    with pytest.raises(SystemExit):
        train_mod.main(["--algo", "recurrent_ppo", "--total-steps", "100"])
    assert "swarm-env[recurrent]" in capsys.readouterr().err
    with pytest.raises(UnsafePolicyError, match="recurrent policy, which needs sb3-contrib"):
        load_network(recurrent_run)
