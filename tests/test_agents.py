"""Smoke tests of the training and evaluation harness (agents/): a few thousand agent-steps."""

from __future__ import annotations

import csv
import json
import pickle

import numpy as np
import pytest

from agents import evaluate as evaluate_mod
from agents import train as train_mod
from agents.backends import make_any_policy
from agents.policies import load_policy
from swarm_env.vector import BoundaryVecEnv, decode_action
from swarm_env.world import World

try:
    import baselines  # noqa: F401

    HAVE_BASELINES = True
except ImportError:  # the baselines package is developed separately
    HAVE_BASELINES = False

WORLD = ["-o", "n_agents=10", "-o", "max_cycles=40"]
HP = ["--hp", "n_steps=16", "--hp", "batch_size=160", "--hp", "n_epochs=2"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A PPO run of 4000 agent-steps through the CLI entry point."""
    out = tmp_path_factory.mktemp("run")
    argv = ["--scenario", "paper_2d_swarm", "--total-steps", "4000", "--num-envs", "2", "--seed", "3"]
    argv += ["--out", str(out), "--eval-every", "2000", "--eval-episodes", "2", "--eval-steps", "30"]
    argv += ["--checkpoint-every", "2000", "--no-progress-bar", *HP, *WORLD]
    assert train_mod.main(argv) == 0
    return out


def test_training_writes_model_statistics_config_and_logs(run_dir):
    for name in (
        "config.json",
        "model.zip",
        "vecnormalize.pkl",
        "best_model.zip",
        "best_vecnormalize.pkl",
        "best.json",
    ):
        assert (run_dir / name).is_file(), name
    config = json.loads((run_dir / "config.json").read_text())
    assert config["algo"] == "ppo" and config["seed"] == 3 and config["slots"] == 20
    assert config["world_overrides"] == {"start_jitter": 0.2, "w_progress": 0.1, "n_agents": 10, "max_cycles": 40}
    assert config["eval_overrides"] == {"start_jitter": 0.05}
    assert config["hyperparams"]["n_steps"] == 16 and config["hyperparams"]["batch_size"] == 160
    assert config["env_kwargs"] == {"frame": "gradient", "action_scale": 8.0}
    assert config["finished"]["steps"] >= 4000
    assert config["world_config"]["n_agents"] == 10
    rows = list(csv.DictReader(open(run_dir / "evaluations.csv")))
    assert len(rows) >= 2 and {"mean_error", "coverage", "collisions", "speed_along", "reward"} <= set(rows[0])
    assert sorted(p.name for p in (run_dir / "checkpoints").glob("model_*_steps.zip"))
    assert list((run_dir / "tb").rglob("events.out.tfevents*"))
    best = json.loads((run_dir / "best.json").read_text())
    assert best["reward"] == max(float(r["reward"]) for r in rows)


def test_saved_model_gives_the_same_actions(run_dir):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    config = json.loads((run_dir / "config.json").read_text())
    env = BoundaryVecEnv("paper_2d_swarm", num_envs=2, **config["env_kwargs"], **config["world_overrides"])
    venv = VecNormalize.load(str(run_dir / "vecnormalize.pkl"), env)
    venv.training = False
    venv.seed(11)
    obs = venv.reset()
    model = PPO.load(run_dir / "model.zip", device="cpu")
    actions, _ = model.predict(obs, deterministic=True)
    again, _ = PPO.load(run_dir / "model.zip", device="cpu").predict(obs, deterministic=True)
    np.testing.assert_array_equal(actions, again)
    # the world-level policy used by evaluation reproduces SB3's pipeline exactly
    policy = load_policy(run_dir, env.world.layout, which="last")
    velocity = policy.act_batch(env.world.observe())
    expected = decode_action(actions.reshape(2, 10, 2), env.normal, env.action_scale)
    np.testing.assert_allclose(velocity, expected, rtol=1e-5, atol=1e-6)
    assert np.abs(velocity).max() > 0


def test_a_run_with_action_power_is_replayed_with_its_curve(tmp_path):
    """``--action-power 2`` is recorded in the run's env_kwargs, and the loaded policy decodes the
    model's actions with that curve, as the training env did (not linearly)."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    out = tmp_path / "run"
    argv = ["--scenario", "paper_2d_swarm", "--total-steps", "400", "--num-envs", "2", "--seed", "3", "--out", str(out)]
    argv += ["--eval-every", "10000", "--eval-episodes", "1", "--eval-steps", "5", "--no-progress-bar"]
    assert train_mod.main(argv + ["--action-power", "2", *HP, *WORLD]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["env_kwargs"]["action_power"] == 2.0
    env = BoundaryVecEnv("paper_2d_swarm", num_envs=2, **config["env_kwargs"], **config["world_overrides"])
    venv = VecNormalize.load(str(out / "vecnormalize.pkl"), env)
    venv.training = False
    venv.seed(11)
    obs = venv.reset()
    actions, _ = PPO.load(out / "model.zip", device="cpu").predict(obs, deterministic=True)
    velocity = load_policy(out, env.world.layout, which="last").act_batch(env.world.observe())
    curved = decode_action(actions.reshape(2, 10, 2), env.normal, env.action_scale, 2.0)
    np.testing.assert_allclose(velocity, curved, rtol=1e-5, atol=1e-6)
    linear = decode_action(actions.reshape(2, 10, 2), env.normal, env.action_scale)
    assert np.abs(velocity - linear).max() > 1e-3


def test_model_round_trip_in_memory(tmp_path):
    config = train_mod.build_config(
        "paper_2d_swarm",
        "ppo",
        320,
        1,
        0,
        {"n_agents": 10},
        {"n_steps": 16, "batch_size": 80},
        None,
        10**9,
        1,
        10**9,
        1,
    )
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    venv = VecNormalize(train_mod.make_vec_env(config))
    model = train_mod.make_model(config, venv, None)
    model.learn(320)
    obs = np.random.default_rng(0).normal(size=(10, venv.observation_space.shape[0])).astype(np.float32)
    before, _ = model.predict(obs, deterministic=True)
    model.save(tmp_path / "m.zip")
    after, _ = PPO.load(tmp_path / "m.zip", device="cpu").predict(obs, deterministic=True)
    np.testing.assert_array_equal(before, after)
    assert not np.array_equal(before, model.predict(obs, deterministic=False)[0])


def test_resume_continues_the_run(run_dir, tmp_path):
    import shutil

    copy = tmp_path / "resumed"
    shutil.copytree(run_dir, copy)
    before = len(list(csv.DictReader(open(copy / "evaluations.csv"))))
    final = train_mod.train(total_steps=6000, resume=copy, progress_bar=False)
    config = json.loads((copy / "config.json").read_text())
    assert config["total_steps"] == 6000 and config["finished"]["steps"] >= 6000
    assert config["seed"] == 3 and config["world_overrides"]["n_agents"] == 10
    assert len(list(csv.DictReader(open(copy / "evaluations.csv")))) > before
    assert {"mean_error", "reward"} <= set(final)
    with open(copy / "vecnormalize.pkl", "rb") as fh:
        norm = pickle.load(fh)
    with open(run_dir / "vecnormalize.pkl", "rb") as fh:
        old = pickle.load(fh)
    assert norm.obs_rms.count > old.obs_rms.count  # the statistics carried on


def test_bad_training_arguments():
    with pytest.raises(ValueError, match="algo"):
        train_mod.build_config("paper_2d_swarm", "dqn", 10, 1, 0, {}, None, None, 1, 1, 1, 1)
    with pytest.raises(TypeError, match="hyper-parameter"):
        train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {}, {"n_stepz": 3}, None, 1, 1, 1, 1)
    with pytest.raises(TypeError, match="unknown keyword"):
        train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {"bogus": 1}, None, None, 1, 1, 1, 1)
    with pytest.raises(FileNotFoundError):
        train_mod.train(total_steps=10, resume="/nonexistent/run", progress_bar=False)
    for bad in (-0.5, "low", float("nan"), True):  # a cap must lie below log_std_init (-1 by default)
        with pytest.raises(ValueError, match="log_std_final must be None or a number below log_std_init"):
            train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {}, {"log_std_final": bad}, None, 1, 1, 1, 1)


def test_fine_tune_continues_a_finished_run_from_its_last_model(run_dir, tmp_path):
    import shutil

    from safetensors.numpy import load_file

    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    before = json.loads((run / "config.json").read_text())["finished"]["steps"]
    best = json.loads((run / "best.json").read_text())
    best.pop("reward")  # as in a run older than its selection key: the fine-tune goes on regardless
    (run / "best.json").write_text(json.dumps(best))
    with pytest.raises(ValueError, match="a fine-tune changes log_std_final only, got"):
        train_mod.fine_tune(run, 960, {"learning_rate": 0.0})
    train_mod.fine_tune(run, 960, {"log_std_final": -4.0}, progress_bar=False)
    config = json.loads((run / "config.json").read_text())
    assert config["fine_tuned"] == {"from_steps": before, "hyperparams": {"log_std_final": -4.0}}
    assert config["total_steps"] == before + 960 and config["finished"]["steps"] >= before + 960
    # capped at -1 - 3 * steps / total from the first rollout on, which starts at the old run's end
    assert load_file(run / "last" / "policy.safetensors")["log_std"].max() < -1 - 3 * before / (before + 960) + 0.05
    with pytest.raises(ValueError, match="has not finished"):
        config.pop("finished")
        (run / "config.json").write_text(json.dumps(config))
        train_mod.fine_tune(run, 960, {"log_std_final": -4.0})


def test_log_std_final_caps_the_action_noise_on_a_line(tmp_path):
    # 3 rollouts of 16 steps x 2 envs x 10 agents (320 agent-steps each) out of 960: the cap before the
    # last rollout is -1 + (-4 + 1) * 640 / 960 = -3, and a learning rate of 0 leaves PPO no other change
    out = tmp_path / "run"
    argv = ["--scenario", "paper_2d_swarm", "--total-steps", "960", "--num-envs", "2", "--out", str(out),
            "--eval-every", "100000", "--eval-episodes", "1", "--eval-steps", "2", "--no-progress-bar",
            "--hp", "n_steps=16", "--hp", "batch_size=160", "--hp", "n_epochs=1", "--hp", "learning_rate=0",
            "--hp", "log_std_final=-4", *WORLD]
    assert train_mod.main(argv) == 0
    from safetensors.numpy import load_file

    np.testing.assert_allclose(load_file(out / "last" / "policy.safetensors")["log_std"], -3.0, atol=1e-6)


def test_eval_writes_table_and_plots_for_the_learned_and_random_policies(run_dir, tmp_path):
    policies = ["random", f"ppo:{run_dir}"] + (["snake"] if HAVE_BASELINES else [])
    argv = ["--scenario", "paper_2d_swarm", "--policies", ",".join(policies), "--episodes", "2", "--seed", "4"]
    argv += ["--steps", "60", "--out", str(tmp_path), "-o", "start_jitter=0.05"]
    assert evaluate_mod.main(argv) == 0
    rows = {r["policy"]: r for r in csv.DictReader(open(tmp_path / "results.csv"))}
    assert list(rows) == policies
    assert set(evaluate_mod.COLUMNS) == set(next(iter(rows.values())))
    md = (tmp_path / "results.md").read_text()
    assert all(f"| {p} |" in md for p in policies) and "mean_error" in md
    assert (tmp_path / "error_vs_time.png").stat().st_size > 1000
    for p in policies:
        assert (tmp_path / f"snapshot_{evaluate_mod._safe_name(p)}.png").is_file()
    assert float(rows["random"]["alive"]) < 1.0  # random velocities up to v_max leave the domain


@pytest.mark.skipif(not HAVE_BASELINES, reason="baselines package not available")
def test_eval_snake_beats_random_on_the_same_seeds():
    rows = evaluate_mod.evaluate(
        "paper_2d_swarm", ["snake", "random"], episodes=2, seed=0, steps=150, start_jitter=0.05
    )
    snake, rand = rows
    assert snake["policy"] == "snake" and snake["reached"] == 2
    assert snake["tracking_error"] < 0.03 < rand["mean_error"]
    assert snake["speed_along"] > 1.0 and snake["alive"] == 1.0


def test_rollout_metrics_on_a_hand_made_policy():
    """A policy that puts every agent on the circle at once and moves it along the tangent at
    speed 2: reached after one step, no error, speed along 2, full coverage."""
    from swarm_env.scenarios import make_config

    config = make_config("paper_2d_swarm", n_agents=8, v_max=1e3)
    world = World(config, num_envs=2)

    class Circler:
        def act_batch(self, obs):  # reads the world: this test knows the answer, no policy would
            pos = world.positions
            r = np.linalg.norm(pos, axis=-1, keepdims=True)
            return (2.0 - r) * pos / r / config.dt + 2.0 * world.sensing.sample.tangent

    r = evaluate_mod.rollout(config, Circler(), episodes=2, seed=0, steps=20, world=world)
    s = evaluate_mod.summarise(r)
    assert s["reached"] == 2 and s["time_to_reach"] == pytest.approx(0.01)
    assert s["final_error"] < 1e-3 and s["alive"] == 1.0
    assert s["speed_along"] == pytest.approx(2.0, rel=0.05)
    assert s["coverage"] == 1.0 and s["collisions"] == 0.0


def test_policy_specs():
    world = World(__import__("swarm_env").make_config("paper_2d_swarm"), num_envs=1)
    with pytest.raises(FileNotFoundError):
        make_any_policy("ppo:/nonexistent", world)
    rand = make_any_policy("random", world, seed=1)
    assert rand.act_batch(np.zeros((1, 25, world.obs_size))).shape == (1, 25, 2)


def test_sac_trains_and_loads(tmp_path):
    final = train_mod.train(
        "paper_2d_swarm",
        algo="sac",
        total_steps=400,
        num_envs=1,
        seed=0,
        out=tmp_path,
        hyperparams={"learning_starts": 100, "batch_size": 32, "buffer_size": 1000},
        eval_every=10**9,
        eval_episodes=1,
        eval_steps=5,
        progress_bar=False,
        n_agents=10,
    )
    assert np.isfinite(final["mean_error"])
    world = World(__import__("swarm_env").make_config("paper_2d_swarm", n_agents=10), num_envs=1)
    world.reset(seed=0)
    policy = make_any_policy(f"sac:{tmp_path}", world)
    assert policy.act_batch(world.observe()).shape == (1, 10, 2)


def test_eval_counts_collisions_from_step_5_beside_all_collisions():
    """``collisions`` counts every agent-step of the episode, ``collisions_after_5`` only those
    from step 5 on (row 0 is the start): two collisions at steps 1-2 and one at step 7."""
    from agents.metrics import Rollout, summarise

    T, E = 10, 2
    collisions = np.zeros((T + 1, E))
    collisions[1:3] = 1.0
    collisions[7] = 1.0
    ones = np.ones((T + 1, E))
    r = Rollout(t=np.arange(T + 1) * 0.01, mean_error=0.01 * ones, max_error=0.02 * ones, coverage=ones,
                collisions=collisions, min_pair_distance=0.1 * ones, alive=ones, speed_along=np.ones((T, E)),
                trail=np.zeros((T + 1, 1, 2)), world=None)
    row = summarise(r)
    assert row["collisions"] == 3.0 and row["collisions_after_5"] == 1.0
