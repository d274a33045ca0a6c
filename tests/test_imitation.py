"""Imitation of scripted teachers (agents.imitation), the action encoding it labels with
(swarm_env.frames.encode_velocity) and the world observation it reads (BoundaryVecEnv.sensed)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import swarm_env
from agents import imitation
from agents.backends import make_any_policy
from swarm_env.frames import decode_action, encode_observation, encode_velocity, local_basis_3d


def _normals(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    theta = rng.uniform(0, 2 * np.pi, shape)
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


@pytest.mark.parametrize("power", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("frame", ["world", "local_2d", "local_3d"])
def test_encode_velocity_inverts_decode_action(frame, power):
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (4, 9, 3 if frame == "local_3d" else 2))
    normal = {"world": None, "local_2d": _normals(rng, (4, 9)),
              "local_3d": local_basis_3d(rng.normal(size=(4, 9, 3)))}[frame]
    velocity = decode_action(actions, normal, 12.0, power)
    np.testing.assert_allclose(encode_velocity(velocity, normal, 12.0, power), actions, atol=1e-6)


def test_encode_velocity_clips_a_speed_beyond_the_bound_to_the_nearest_action():
    normal = np.array([[0.0, 1.0]])  # n along y, t = (-1, 0)
    got = encode_velocity(np.array([[30.0, 6.0]]), normal, 12.0, 2.0)
    # along n: 6 / 12 = 0.5, uncurved to sqrt(0.5); along t: -30 / 12, beyond the bound: -1
    np.testing.assert_allclose(got, [[np.sqrt(0.5), -1.0]], rtol=1e-6)


@pytest.mark.parametrize("frame", ["world", "gradient_log"])
def test_sensed_is_the_world_observation_the_returned_one_encodes(frame):
    env = swarm_env.vector_env("paper_2d_swarm", num_envs=2, frame=frame, n_agents=5, max_cycles=3)
    obs = env.reset()
    for _ in range(4):  # past an autoreset too: sensed is then the next episode's first
        assert env.sensed.shape == (2, 5, max(s.stop for s in env.world.layout.values()))
        encoded, _ = encode_observation(env.sensed, env.world.layout, frame, env.world.alive)
        np.testing.assert_array_equal(encoded.reshape(10, -1), obs)
        obs, _, _, _ = env.step(np.zeros((10, 2), dtype=np.float32))


def test_the_teachers_are_the_tables_laws_by_world_and_size():
    assert imitation.teacher_spec("swarm/clean", 25) == "snake+shield"
    assert imitation.teacher_spec("swarm_long/lag", 100) == "gradient-tangent+shield"
    assert imitation.teacher_spec("moving_a015/noisy", 50) == "snake+shield"
    assert imitation.teacher_spec("gyre/failures", 25) == "gradient-tangent+shield"
    with pytest.raises(ValueError, match="no teacher for the world 'pond/clean'.*swarm"):
        imitation.teacher_spec("pond/clean", 25)
    with pytest.raises(ValueError, match="up to N = 100"):
        imitation.teacher_spec("swarm/clean", 200)


def test_a_teachers_label_decodes_to_the_teachers_command():
    from agents.world_mix import WorldMixVecEnv

    kwargs = {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 2}
    env = WorldMixVecEnv("generalist_2d", seed=4, env_kwargs=kwargs)
    env.reset()
    teachers: dict = {}
    for _ in range(3):
        labels = imitation.teacher_actions(env, teachers)
        start = 0
        for m, w in enumerate(env.worlds):
            n = w.n_agents
            law = make_any_policy(imitation.teacher_spec(env.kinds_now[m], n), w.world)
            want = law.act_batch(w.sensed)[0]
            _, normal = encode_observation(w.sensed, w.world.layout, w.frame, w.world.alive)
            got = decode_action(labels[start:start + n][None], normal, 12.0, 2.0)[0]
            inside = np.abs(encode_velocity(want[None], normal, 12.0, 1.0)[0]).max(axis=-1) < 0.999
            alive = w.world.alive[0] & inside
            assert alive.any()
            np.testing.assert_allclose(got[alive], want[alive], rtol=1e-4, atol=1e-4)
            start += n
        env.step(labels)


def test_fit_moves_the_mean_action_to_the_teachers():
    from agents.safe_policy import load_network
    from agents.warm_start import policy_directory

    policy, _ = load_network(policy_directory("pretrained:generalist_2d"))
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(512, policy.observation_space.shape[0])).astype(np.float32)
    target = np.clip(rng.normal(0.3, 0.2, size=(512, 2)), -1, 1).astype(np.float32)
    demos = imitation.Demonstrations(obs, target, imitation.Counter())
    before = np.mean((imitation.mean_action(policy, obs) - target) ** 2)
    losses = imitation.fit(policy, demos, epochs=30, batch_size=128, learning_rate=1e-3)
    after = np.mean((imitation.mean_action(policy, obs) - target) ** 2)
    assert losses[-1] < losses[0] and after < 0.5 * before


def test_distil_writes_a_run_that_validates_and_warm_starts(tmp_path):
    from agents.policies import load_policy
    from agents.warm_start import checked_warm_start
    from swarm_env.world import World

    out = imitation.distil(tmp_path / "bc", rounds=2, steps=3, epochs=1, threads=1)
    config = json.loads((out / "config.json").read_text())
    record = config["imitation"]
    assert [r["stepped_by"] for r in record["log"]] == ["teachers", "student"]
    assert record["log"][1]["samples"] > record["log"][0]["samples"] > 0
    assert config["warm_start"]["policy"] == "pretrained:generalist_2d"
    assert checked_warm_start(f"ppo:{out}@last")["weights_sha256"] != config["warm_start"]["weights_sha256"]
    world = World(swarm_env.make_config("paper_2d_swarm"), 1)
    policy = load_policy(out, world.layout, which="last")
    assert policy.act_batch(_reset(world)).shape == (1, 25, 2)


def _reset(world):
    world.reset(seed=0)
    return world.observe()
