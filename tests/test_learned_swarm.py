"""The parts of issue 16's learned swarm: the deepsets encoder, the centralised critic's state,
training with faults drawn per episode, and a run of all three that loads and acts at any size."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from agents import train as train_mod
from agents.backends import make_any_policy
from agents.encoders import SwarmFeatures
from agents.fault_mix import FaultMixVecEnv, fault_overrides
from swarm_env import make_config
from swarm_env.vector import BoundaryVecEnv, critic_state_block
from swarm_env.world import World


def _env(**kw) -> BoundaryVecEnv:
    return BoundaryVecEnv("paper_2d_swarm", num_envs=2, frame="gradient_log", n_agents=8, start_jitter=0.05, **kw)


def _features(encoder: str, env: BoundaryVecEnv, critic: str = "local") -> SwarmFeatures:
    torch.manual_seed(0)
    layout = {k: (s.start, s.stop) for k, s in env.obs_layout.items()}
    return SwarmFeatures(env.observation_space, layout, encoder=encoder, critic=critic)


def _permute_proximity(obs: np.ndarray, layout: dict, order: list[int]) -> np.ndarray:
    out = obs.copy()
    rel = obs[:, layout["proximity_rel"]].reshape(len(obs), -1, 2)
    out[:, layout["proximity_rel"]] = rel[:, order].reshape(len(obs), -1)
    out[:, layout["proximity_mask"]] = obs[:, layout["proximity_mask"]][:, order]
    return out


@pytest.mark.parametrize("encoder", ["deepsets", "attention"])
def test_set_encoders_ignore_the_order_and_the_dead_slots_of_the_neighbours(encoder):
    env = _env()
    obs = env.reset()
    lay = env.obs_layout
    order = [2, 0, 3, 1]
    shuffled = _permute_proximity(obs, lay, order)
    ds, mlp = _features(encoder, env), _features("mlp", env)
    with torch.no_grad():
        a, b = ds(torch.as_tensor(obs)), ds(torch.as_tensor(shuffled))
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
        # the flat MLP's input is the layout itself: a permutation changes it
        assert not torch.allclose(mlp(torch.as_tensor(obs)), mlp(torch.as_tensor(shuffled)))
        # a masked slot's contents are not read
        masked = obs.copy()
        assert obs[:, lay["proximity_mask"].start].all()  # every agent has a nearest neighbour
        masked[:, lay["proximity_mask"].start] = 0.0
        garbage = masked.copy()
        garbage[:, lay["proximity_rel"].start: lay["proximity_rel"].start + 2] = 123.0
        torch.testing.assert_close(ds(torch.as_tensor(masked)), ds(torch.as_tensor(garbage)))
        assert not torch.allclose(ds(torch.as_tensor(masked)), a)
        # no live neighbour at all: finite features, the pooled part zero
        alone = obs.copy()
        alone[:, lay["proximity_mask"]] = 0.0
        alone[:, lay["link_mask"]] = 0.0
        f = ds(torch.as_tensor(alone))
        assert torch.isfinite(f).all() and (f[:, -64:] == 0).all()


def _swap_links(obs: np.ndarray, layout: dict, a: int, b: int) -> np.ndarray:
    """``obs`` with the link slots ``a`` and ``b`` swapped (relative position, ``link_dC``, mask)."""
    out = obs.copy()
    rel = obs[:, layout["link_rel"]].reshape(len(obs), -1, 2).copy()
    rel[:, [a, b]] = rel[:, [b, a]]
    out[:, layout["link_rel"]] = rel.reshape(len(obs), -1)
    for block in ("link_dC", "link_mask"):
        values = obs[:, layout[block]].copy()
        values[:, [a, b]] = values[:, [b, a]]
        out[:, layout[block]] = values
    return out


def test_link_order_tells_the_ring_slots_apart_and_keeps_the_proximity_slots_a_set():
    """With ``link_order`` an entity says which ring slot (``i-2, i-1, i+1, i+2``) it fills: swapping
    the links ``i-2`` and ``i-1`` changes the features, where the plain encoder reads the links as a
    set; the proximity slots stay a set either way."""
    env = _env()
    obs = env.reset()
    rng = np.random.default_rng(0)
    for _ in range(3):  # off the start's symmetric ring, so the two links differ
        obs, *_ = env.step(rng.uniform(-0.5, 0.5, size=(len(obs), 2)))
    lay = env.obs_layout
    swapped = _swap_links(obs, lay, 0, 1)
    assert not np.array_equal(swapped, obs)
    plain = _features("deepsets", env)
    torch.manual_seed(0)
    ordered = SwarmFeatures(env.observation_space, {k: (s.start, s.stop) for k, s in lay.items()}, link_order=True)
    assert ordered.phi[0].in_features == 2 + 2 + 5  # rel, distance, dC, the four slots and proximity
    with torch.no_grad():
        torch.testing.assert_close(plain(torch.as_tensor(obs)), plain(torch.as_tensor(swapped)), rtol=1e-5, atol=1e-6)
        assert not torch.allclose(ordered(torch.as_tensor(obs)), ordered(torch.as_tensor(swapped)))
        shuffled = _permute_proximity(obs, lay, [2, 0, 3, 1])
        torch.testing.assert_close(ordered(torch.as_tensor(obs)), ordered(torch.as_tensor(shuffled)), rtol=1e-5, atol=1e-6)


def test_with_link_order_starts_as_the_network_it_copies_and_loads_back(tmp_path):
    """``with_link_order`` gives the shipped stage-2 generalist's network with labelled link slots, acting
    bit for bit as the original on the mixture's states; its export records the option and loads
    back to the same actions. It refuses a network that has the option already, and the option
    is refused on the flat MLP, which has no link entities."""
    import json

    from agents.encoders import with_link_order
    from agents.imitation import mean_action
    from agents.runs import world_overrides
    from agents.safe_policy import export_policy, load_network
    from agents.warm_start import policy_directory, trained_config
    from agents.world_mix import WorldMixVecEnv

    spec = "pretrained:generalist_2d_stage2"  # the imitation stage's start, without the option
    shipped, _ = load_network(policy_directory(spec))
    config = trained_config(spec)
    env = WorldMixVecEnv("generalist_2d_long100", seed=3, env_kwargs=config["env_kwargs"], overrides=world_overrides(config))
    obs = env.reset()
    for _ in range(5):
        obs, *_ = env.step(mean_action(shipped, obs))
    ordered = with_link_order(shipped)
    assert ordered.features_extractor.link_order and not shipped.features_extractor.link_order
    np.testing.assert_array_equal(mean_action(ordered, obs), mean_action(shipped, obs))
    export_policy(ordered, tmp_path / "ordered", None, "ppo")
    meta = json.loads((tmp_path / "ordered" / "policy.json").read_text())
    assert meta["policy_kwargs"]["features_extractor_kwargs"]["link_order"] is True
    loaded, _ = load_network(tmp_path / "ordered")
    assert loaded.features_extractor.link_order
    np.testing.assert_array_equal(mean_action(loaded, obs), mean_action(ordered, obs))
    with pytest.raises(ValueError, match="without link_order"):
        with_link_order(ordered)
    layout = {k: (s.start, s.stop) for k, s in _env().obs_layout.items()}
    with pytest.raises(ValueError, match="link_order labels the link entities"):
        SwarmFeatures(_env().observation_space, layout, encoder="mlp", link_order=True)


def test_the_set_encoders_run_in_3d_in_the_world_frame_with_the_links_c_made_relative():
    env = BoundaryVecEnv("paper_3d_surface", num_envs=1, frame="world", start_jitter=0.05)
    obs = env.reset()
    lay = env.obs_layout
    for encoder in ("deepsets", "attention"):
        feats = _features(encoder, env)
        with torch.no_grad():
            f = feats(torch.as_tensor(obs))
            # adding a constant to every C (the agent's and its links') changes no entity
            shifted = obs.copy()
            shifted[:, lay["link_C"]] += 0.5 * obs[:, lay["link_mask"]]
            shifted[:, lay["C"]] += 0.5
            g = feats(torch.as_tensor(shifted))
        assert f.shape == (125, feats.actor_dim) and torch.isfinite(f).all()
        # the entities are the same, so the pooled features are (attention's query reads the own C,
        # so there only the max half is)
        start = len(feats._own) + (0 if encoder == "deepsets" else 32)
        torch.testing.assert_close(f[:, start:], g[:, start:], rtol=1e-5, atol=1e-5)


def test_critic_state_block_is_the_world_state_seen_from_each_agent():
    env = _env(critic_state=True)
    obs = env.reset()
    env.step(np.zeros((16, 2), np.float32))
    obs, *_ = env.step(np.zeros((16, 2), np.float32))
    block = obs[:, env.obs_layout["critic_state"]].reshape(2, 8, -1)
    world = env.world
    np.testing.assert_allclose(block[..., :2], world.positions, rtol=1e-6)
    np.testing.assert_allclose(block[..., 2], 2 * world.config.dt / (world.config.max_cycles * world.config.dt))
    state = world.state()  # positions (N * 2), alive (N), time
    others = block[0, 0, 3:].reshape(8, 3)
    np.testing.assert_allclose(others[:, :2].reshape(-1), state[0, :16], rtol=1e-6)
    np.testing.assert_array_equal(others[:, 2], state[0, 16:24])
    assert block.shape[-1] == critic_state_block(world).shape[-1] == 3 + 8 * 3


def test_central_critic_is_never_read_by_the_actor(tmp_path):
    final = train_mod.train("paper_2d_swarm", total_steps=1600, num_envs=2, seed=0, out=tmp_path,
                            hyperparams={"n_steps": 16, "batch_size": 160, "n_epochs": 1, "encoder": "deepsets",
                                         "critic": "central"},
                            env_kwargs={"frame": "gradient_log"}, eval_every=10**9, eval_episodes=1, eval_steps=5,
                            progress_bar=False, n_agents=10, max_cycles=40)
    assert np.isfinite(final["mean_error"])
    config = json.loads((tmp_path / "config.json").read_text())
    assert config["env_kwargs"]["critic_state"] is True
    from stable_baselines3 import PPO

    model = PPO.load(tmp_path / "model.zip", device="cpu")
    env = BoundaryVecEnv("paper_2d_swarm", num_envs=1, frame="gradient_log", critic_state=True, n_agents=10)
    obs = torch.as_tensor(env.reset())
    other = obs.clone()
    other[:, env.obs_layout["critic_state"]] += 1.0
    with torch.no_grad():
        torch.testing.assert_close(model.policy.get_distribution(obs).distribution.mean,
                                   model.policy.get_distribution(other).distribution.mean)
        assert not torch.allclose(model.policy.predict_values(obs), model.policy.predict_values(other))


def test_fault_mix_draws_faults_per_episode_and_keeps_the_autoreset_contract():
    kinds = ["clean", "noisy", "failures", "lossy", "lag"]
    env = FaultMixVecEnv("paper_2d_swarm", 4, kinds, seed=1, env_kwargs={"frame": "gradient_log"},
                         overrides={"n_agents": 6, "max_cycles": 5})
    obs = env.reset()
    assert obs.shape == (24, env.observation_space.shape[0])
    seen = set(env.kinds_now)
    configs = {m: w.config for m, w in enumerate(env.worlds)}
    for step in range(5 * 6):
        obs, rew, done, info = env.step(np.zeros((24, 2), np.float32))
        if (step + 1) % 5 == 0:  # every world's episode ends together here
            assert done.all() and all("terminal_observation" in i for i in info)
            seen |= set(env.kinds_now)
    assert seen == set(kinds)
    assert any(env.worlds[m].config is not configs[m] for m in configs)  # worlds were rebuilt
    for m, world in enumerate(env.worlds):
        cfg = world.config
        kind = env.kinds_now[m]
        assert (cfg.noise_c > 0) == (kind == "noisy") and (cfg.message_loss > 0) == (kind == "lossy")
        assert (cfg.actuation_lag > 0) == (kind == "lag") and (cfg.failure_rate > 0) == (kind == "failures")
    # a live field set on the mix holds in the worlds drawn after it too
    env.set_attr("w_error", 2.5)
    for _ in range(5):
        env.step(np.zeros((24, 2), np.float32))
    assert all(w.config.w_error == 2.5 for w in env.worlds)
    # intensities are the fault scenario's, scaled by the factor
    assert fault_overrides("paper_2d_swarm", "noisy", 1.5)["noise_c"] == pytest.approx(1.5 * 0.01)
    with pytest.raises(ValueError, match="unknown fault kind 'gusts'"):
        FaultMixVecEnv("paper_2d_swarm", 2, ["gusts"])


def test_a_deepsets_policy_trained_with_faults_runs_on_any_swarm_size(tmp_path):
    train_mod.train("paper_2d_swarm", total_steps=1600, num_envs=2, seed=0, out=tmp_path,
                    hyperparams={"n_steps": 16, "batch_size": 160, "n_epochs": 1, "encoder": "deepsets"},
                    env_kwargs={"frame": "gradient_log"}, eval_every=800, eval_episodes=1, eval_steps=5,
                    progress_bar=False, train_faults=["clean", "noisy", "lag"], n_agents=10, max_cycles=40)
    for n in (5, 10, 40):
        world = World(make_config("paper_2d_swarm", n_agents=n, start_jitter=0.05), num_envs=2)
        world.reset(seed=0)
        policy = make_any_policy(f"ppo:{tmp_path}", world)
        v = policy.act_batch(world.observe())
        assert v.shape == (2, n, 2) and np.isfinite(v).all() and np.abs(v).max() > 0


def test_side_by_side_gif_and_learning_curves_of_several_runs(tmp_path):
    from PIL import Image

    from agents.curves import plot_curves
    from agents.side_by_side import side_by_side

    gif = side_by_side("paper_2d_swarm", ["snake", "gradient-tangent"], 3, str(tmp_path / "s.gif"), frames=3,
                       steps=6, n_agents=8)
    with Image.open(gif) as im:
        assert im.n_frames == 3 and im.size[0] > 1.8 * im.size[1]  # two panels side by side
    for name, speed in (("a", 1.0), ("b", 2.0)):
        (tmp_path / name).mkdir()
        (tmp_path / name / "evaluations.csv").write_text(
            "steps,mean_error,tracking_error,speed_along,collisions\n"
            f"1000,0.1,0.05,{speed},3\n2000,0.05,0.01,{speed},1\n")
    out = plot_curves([str(tmp_path / "a"), str(tmp_path / "b")], ["IPPO", "MAPPO"], str(tmp_path / "c.png"))
    with Image.open(out) as im:
        assert im.size[0] > 3 * im.size[1]
    with pytest.raises(ValueError, match="one label per run"):
        plot_curves([str(tmp_path / "a")], ["x", "y"], str(tmp_path / "d.png"))


#: The models docs/rl's tables cite, committed as weights + JSON (no pickle): the training records
#: of docs/rl, and the ones shipped in the package (pretrained:NAME).
COMMITTED = ["ppo:docs/rl/ppo_deepsets", "ppo:docs/rl/ppo_mlp", "ppo:docs/rl/ppo_deepsets_faults", "ppo:docs/rl/mappo_deepsets",
             "pretrained:deepsets_2d_swarm", "pretrained:deepsets_2d_faults_memory", "pretrained:deepsets_2d_paper_set"]


@pytest.mark.parametrize("spec", COMMITTED)
def test_committed_learned_swarm_loads_and_acts(spec):
    """Each committed model loads from the repository or the package (no training, no pickle) and
    drives an episode on the scenario and information set it was trained for, at its training
    size and at N = 50."""
    from pathlib import Path

    from agents.backends import _resolved
    from swarm_env import episodes

    kind, _, where = _resolved(spec).partition(":")
    run_dir = Path(where) if Path(where).is_absolute() else Path(__file__).resolve().parents[1] / where
    assert not list(run_dir.glob("*.zip")) and not list(run_dir.glob("*.pkl"))
    assert (run_dir / "policy.safetensors").is_file() and (run_dir / "config.json").is_file()
    config = json.loads((run_dir / "config.json").read_text())
    observe = config["world_overrides"].get("observe", "full")
    for n in (25, 50):
        world = World(make_config(config["scenario"], observe=observe, n_agents=n, max_cycles=30), num_envs=2)
        record = episodes.run_episodes(world, make_any_policy(f"ppo:{run_dir}", world), seed=1)
        assert record.steps == 30 and np.isfinite(record.actions).all()
        # it acts: every living agent moves outwards from the start ring towards the circle
        assert record.relative_error[-1].mean() < record.relative_error[0].mean()


def test_the_shield_keeps_every_sensed_pair_apart_and_leaves_far_agents_alone():
    """Two agents driven straight at each other at speed 15 (0.15 a step, three times their gap
    of 0.05 beyond keep = 0.1) stop at keep; a pair already closer than keep opens to it; a third
    agent far from both keeps its command exactly."""
    from agents.shield import SeparationShield

    class Push:
        def act_batch(self, obs):
            return np.array([[[15.0, 0.0], [-15.0, 0.0], [3.0, 4.0]]])

    for gap in (0.15, 0.03):
        world = World(make_config("paper_2d_swarm", n_agents=3), num_envs=1)
        world.reset(positions=np.array([[[1.0, 0.0], [1.0 + gap, 0.0], [-1.5, 0.0]]]))
        shield = SeparationShield(Push(), world.layout, world.config.dt, world.config.min_distance)
        v = shield.act_batch(world.observe())
        np.testing.assert_array_equal(v[0, 2], [3.0, 4.0])
        world.step(v)
        d = np.linalg.norm(world.positions[0, 0] - world.positions[0, 1])
        assert d == pytest.approx(0.1, abs=1e-6), gap
    with pytest.raises(ValueError, match="margin must be a number >= 1"):
        SeparationShield(Push(), world.layout, 0.01, 0.05, margin=0.5)


def test_the_vector_env_shield_acts_inside_the_step_as_the_policy_shield_does():
    """``BoundaryVecEnv(shield=2)`` (training behind the shield): actions that drive agents 0 and
    1 at each other (0.075 a step each, the gap is 0.15) are cut at the step so that the pair stops at keep = 0.1, as the
    policy-side shield cuts it; without the option the pair collides; the action a policy sends
    is not changed; a margin below 1 is refused."""
    from swarm_env.vector import BoundaryVecEnv

    gaps = {}
    for shield in (None, 2.0):
        env = BoundaryVecEnv("paper_2d_swarm", 1, frame="world", action_scale=15.0, shield=shield, n_agents=3)
        env.reset()
        env.world.reset(positions=np.array([[[1.0, 0.0], [1.15, 0.0], [-1.5, 0.0]]]))
        env._observe()
        actions = np.array([[0.5, 0.0], [-0.5, 0.0], [0.0, 0.5]], dtype=np.float32)
        sent = actions.copy()
        env.step(actions)
        np.testing.assert_array_equal(actions, sent)
        gaps[shield] = float(np.linalg.norm(env.world.positions[0, 0] - env.world.positions[0, 1]))
        np.testing.assert_allclose(env.world.positions[0, 2], [-1.5, 0.075])  # far: unchanged command
    assert gaps[2.0] == pytest.approx(0.1, abs=1e-6)
    assert gaps[None] < 1e-9  # they meet
    with pytest.raises(ValueError, match="margin must be a number >= 1"):
        BoundaryVecEnv("paper_2d_swarm", 1, shield=0.5)


def test_the_shield_refuses_what_it_cannot_use_and_changes_nothing():
    """A margin that is not a real number is a TypeError, numpy numbers are margins; commands of
    the wrong shape are a ValueError naming the shape expected; the vector env's shield cannot be
    switched by set_attr (it would skip the checks and the sensing the shield reads)."""
    from swarm_env.shield import check_margin, shield_velocities

    assert check_margin(np.float32(2.0)) == 2.0 and check_margin(np.int64(3)) == 3.0
    for bad in ("2", None, True, [2.0]):
        with pytest.raises(TypeError, match="margin must be a real number"):
            check_margin(bad)
    world = World(make_config("paper_2d_swarm"), num_envs=2)
    world.reset(seed=0)
    obs = world.observe()
    with pytest.raises(ValueError, match=r"commands of shape \(2, 25, 2\)"):
        shield_velocities(np.zeros((2, 25, 3)), obs, world.layout, 0.1, 0.01)
    env = BoundaryVecEnv("paper_2d_swarm", 1, shield=2.0)
    with pytest.raises(AttributeError, match="fixed when the env is built"):
        env.set_attr("shield", 0.5)
    assert env.shield == 2.0


def test_a_run_trained_behind_the_shield_is_evaluated_behind_its_own_margin(tmp_path):
    """``ppo:DIR+shield`` uses the margin the run in DIR was trained behind (its config's
    env_kwargs), and 2 for a run trained without one."""
    import shutil
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "docs" / "rl" / "ppo_deepsets"
    run = tmp_path / "run"
    shutil.copytree(src, run)
    world = World(make_config("paper_2d_swarm"), num_envs=1)
    assert make_any_policy(f"ppo:{run}+shield", world).keep == pytest.approx(2 * world.config.min_distance)
    config = json.loads((run / "config.json").read_text())
    config["env_kwargs"]["shield"] = 3.0
    (run / "config.json").write_text(json.dumps(config))
    assert make_any_policy(f"ppo:{run}+shield", world).keep == pytest.approx(3 * world.config.min_distance)


def test_summary_marks_each_target_from_the_csv_files(tmp_path):
    from agents.summary import summary

    header = "policy,mean_error,tracking_error,final_error,time_to_reach,reached,speed_along,coverage,collisions,min_pair_distance,alive\n"
    (tmp_path / "paper_2d_swarm").mkdir()
    (tmp_path / "paper_2d_swarm" / "results.csv").write_text(
        header + "snake,0.010,0.0001,0,0,8,2.0,1,0,0.02,1\n"
        "ppo:docs/rl/good,0.009,0.00019,0,0,8,1.5,1,0.5,0.02,1\n"
        "ppo:docs/rl/loose,0.009,0.00021,0,0,8,1.5,1,0.5,0.02,1\n")
    (tmp_path / "faults" / "paper_2d_swarm_noisy").mkdir(parents=True)
    (tmp_path / "faults" / "paper_2d_swarm_noisy" / "results.csv").write_text(
        header + "snake,0.015,0.005,0,0,8,2.0,1,0,0.02,1\nppo:docs/rl/good,0.0144,0.004,0,0,8,2,1,0,0.02,1\n")
    text = summary(tmp_path)
    assert "| good | 0.90% | 0.02% (1.9) | 1.50 | 0.5 | 0.020 | yes |" in text
    assert "| loose | 0.90% | 0.02% (2.1) | 1.50 | 0.5 | 0.020 | **no** |" in text
    assert "| paper_2d_swarm_noisy | good | 1.44% | 0.40% | 0.0 | yes | 1.60 |" in text


def test_history_block_is_the_previous_steps_distance_blocks_in_training_and_in_the_policy(tmp_path):
    """The vec env's ``history`` (k = 2) holds, oldest first, the frame's C_minus_C0,
    distance_estimate and distance_log of the two previous steps (the present repeated at an
    episode's start, again after an autoreset); a trained policy with a memory rebuilds the same
    block from the world's observations, and forgets it at reset."""
    from agents.policies import load_policy

    env = _env(history=2, max_cycles=4)
    names = ("C_minus_C0", "distance_estimate", "distance_log")
    cols = [env.obs_layout[k].start for k in names]
    seen = [env.reset()]
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs, _, done, info = env.step(rng.uniform(-1, 1, (16, 2)).astype(np.float32))
        seen.append(info[0]["terminal_observation"][None].repeat(16, 0) if done[0] else obs)
        if done[0]:
            seen.append(obs)
    h = lambda o: o[:, env.obs_layout["history"]].reshape(len(o), 2, 3)  # noqa: E731
    np.testing.assert_array_equal(h(seen[0]), np.stack([seen[0][:, cols]] * 2, axis=1))
    np.testing.assert_array_equal(h(seen[2]), np.stack([seen[0][:, cols], seen[1][:, cols]], axis=1))
    np.testing.assert_array_equal(h(seen[3]), np.stack([seen[1][:, cols], seen[2][:, cols]], axis=1))
    # step 4 ends the 4-step episode: its terminal observation remembers steps 2 and 3, and the
    # first observation of the next episode (seen[5]) starts a new past
    np.testing.assert_array_equal(h(seen[4])[0], np.stack([seen[2][0, cols], seen[3][0, cols]]))
    np.testing.assert_array_equal(h(seen[5]), np.stack([seen[5][:, cols]] * 2, axis=1))
    np.testing.assert_array_equal(h(seen[6]), np.stack([seen[5][:, cols]] * 2, axis=1))
    train_mod.train("paper_2d_swarm", total_steps=800, num_envs=2, seed=0, out=tmp_path,
                    hyperparams={"n_steps": 16, "batch_size": 160, "n_epochs": 1, "encoder": "deepsets"},
                    env_kwargs={"frame": "gradient_log", "history": 2}, eval_every=10**9, eval_episodes=1,
                    eval_steps=5, progress_bar=False, n_agents=8, max_cycles=40)
    world = World(make_config("paper_2d_swarm", n_agents=8, start_jitter=0.05), num_envs=2)
    world.reset(seed=0)
    policy = load_policy(tmp_path, world.layout)
    first = policy.act_batch(world.observe())
    world.step(first)
    policy.act_batch(world.observe())
    world.reset(seed=0)
    policy.reset()
    np.testing.assert_array_equal(policy.act_batch(world.observe()), first)
