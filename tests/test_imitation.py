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
        encoded, normal = encode_observation(env.sensed, env.world.layout, frame, env.world.alive)
        np.testing.assert_array_equal(encoded.reshape(10, -1), obs)
        assert (normal is None) == (env.normal is None) and (normal is None or np.array_equal(normal, env.normal))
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
    assert imitation.teacher_spec("curve/clean", 14, dim=3) == "gradient-tangent+shield"
    assert imitation.teacher_spec("deforming/clean", 125, dim=3) == imitation.START
    with pytest.raises(ValueError, match="no teacher for the world 'gyre/clean'; the 3D teachers"):
        imitation.teacher_spec("gyre/clean", 25, dim=3)


@pytest.mark.parametrize("mixture, kwargs", [
    ("generalist_2d", {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 2}),
    ("generalist_3d", {"frame": "local_padded", "action_scale": 12.0}),
])
def test_a_teachers_label_decodes_to_the_teachers_command(mixture, kwargs):
    from agents.world_mix import WorldMixVecEnv

    power = kwargs.get("action_power", 1.0)
    # two-step episodes where a draw does not set its own: slots are redrawn, and their teachers remade
    env = WorldMixVecEnv(mixture, seed=4, env_kwargs=kwargs, overrides={"max_cycles": 2})
    env.reset()
    teachers: dict = {}
    first = "pretrained:generalist_3d_stage1"  # the spheres' teacher in 3D (imitation.START)
    worlds_seen = set()
    for _ in range(5):
        labels = imitation.teacher_actions(env, teachers, first)
        start = 0
        for m, w in enumerate(env.worlds):
            n = w.n_agents
            spec = imitation.teacher_spec(env.kinds_now[m], n, w.config.dim)
            law = make_any_policy(first if spec == imitation.START else spec, w.world)
            want = law.act_batch(w.sensed)[0]
            _, normal = encode_observation(w.sensed, w.world.layout, w.frame, w.world.alive)
            got = decode_action(labels[start:start + n][None], normal, 12.0, power)[0]
            inside = np.abs(encode_velocity(want[None], normal, 12.0, 1.0)[0]).max(axis=-1) < 0.999
            alive = w.world.alive[0] & inside
            assert alive.any()
            np.testing.assert_allclose(got[alive], want[alive], rtol=1e-4, atol=1e-4)
            start += n
            worlds_seen.add(id(w))
        env.step(labels)
    assert len(worlds_seen) > len(env.worlds)  # some slot was redrawn in the loop


def test_a_teacher_behind_the_shield_keeps_the_margin_of_its_worlds_fault():
    from swarm_env.shield import shield_velocities
    from swarm_env.world import World

    # a crowded start (ring of radius 0.1 for 25 agents, 0.025 apart), where the shield acts
    world = World(swarm_env.make_config("paper_2d_swarm_lag", start_radius=0.1), 1)
    obs = _reset(world)
    law = make_any_policy("snake", world).act_batch(obs)
    c = world.config
    for kind, keep in (("swarm/lag", 4.0), ("swarm/clean", 2.0)):
        got = imitation.make_teacher("snake+shield", kind, world, {"lag": 4.0}).act_batch(obs)
        np.testing.assert_allclose(got, shield_velocities(law, obs, world.layout, keep * c.min_distance, c.dt))
    wide = imitation.make_teacher("snake+shield", "swarm/lag", world, {"lag": 4.0}).act_batch(obs)
    assert not np.allclose(wide, imitation.make_teacher("snake+shield", "swarm/lag", world).act_batch(obs))


def test_the_start_as_teacher_needs_the_start_named():
    from agents.world_mix import WorldMixVecEnv

    env = WorldMixVecEnv("generalist_3d", seed=4, env_kwargs={"frame": "local_padded", "action_scale": 12.0})
    env.reset()
    with pytest.raises(ValueError, match="is the start policy, and none was given"):
        imitation.teacher_actions(env, {})


def test_approach_hands_the_first_steps_of_the_snakes_worlds_to_the_start_behind_the_shield():
    from agents.world_mix import WorldMixVecEnv

    start = "pretrained:generalist_2d_stage2"
    # 4-step episodes (but the N = 100 slot's long draws, which the gradient law teaches): the
    # approach must start again with each new episode
    env = WorldMixVecEnv("generalist_2d_long100", seed=6, overrides={"max_cycles": 4},
                         env_kwargs={"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 4})
    env.reset()
    lag = env.kinds_now.index("swarm/lag")
    assert imitation.teacher_spec("swarm/lag", env.worlds[lag].n_agents) == "snake+shield"  # the snake's, under lag
    with pytest.raises(ValueError, match="approach needs the start policy"):
        imitation.teacher_actions(env, {}, None, approach=3)
    with_approach, without, restarted = {}, {}, False
    for step in range(7):
        bounds = np.concatenate([[0], np.cumsum([w.slot_mask.size for w in env.worlds])])
        taught = np.zeros(bounds[-1], bool)  # the slots the start teaches now
        for m, w in enumerate(env.worlds):
            snake = imitation.teacher_spec(env.kinds_now[m], w.n_agents) == "snake+shield"
            taught[bounds[m]:bounds[m + 1]] = snake and not env.kinds_now[m].endswith("/lag") and w.world.steps[0] < 3
            restarted |= bool(step >= 4 and snake and w.world.steps[0] == 0)
        got = imitation.teacher_actions(env, with_approach, start, approach=3)
        plain = imitation.teacher_actions(env, without, start)
        np.testing.assert_array_equal(got[~taught], plain[~taught])  # the gradient law, lag, and the snake after step 3
        assert taught.any() == (step % 4 < 3)
        if taught.any():
            assert not np.allclose(got[taught], plain[taught])
        if step == 0:  # the start behind the shield, fresh, on a snake world's first step
            m = next(m for m in range(len(env.worlds)) if taught[bounds[m]])
            w = env.worlds[m]
            first = imitation.make_teacher(start + "+shield", env.kinds_now[m], w.world)
            ours = encode_velocity(first.act_batch(w.sensed), w.normal, 12.0, 2.0)
            np.testing.assert_array_equal(got[bounds[m]:bounds[m + 1]], ours.reshape(-1, 2))
        env.step(plain)
    assert restarted  # a snake world began a new episode inside the loop
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="approach must be an int >= 0"):
            imitation.check_approach(bad)


def test_a_handover_acts_as_first_in_the_envs_still_in_their_first_steps_and_as_then_after():
    class Constant:
        def __init__(self, value):
            self.value, self.calls = value, 0

        def act_batch(self, obs):
            self.calls += 1
            return np.full((obs.shape[0], obs.shape[1], 2), self.value)

    world = swarm_env.World(swarm_env.make_config("paper_2d_swarm", n_agents=4), num_envs=3)
    first, then = Constant(1.0), Constant(2.0)
    policy = imitation.Handover(first, then, world, 3)
    world.steps[:] = [0, 2, 5]
    got = policy.act_batch(np.zeros((3, 4, 7)))
    np.testing.assert_array_equal(got[:, :, 0], [[1.0] * 4, [1.0] * 4, [2.0] * 4])
    world.steps[:] = 3  # every env past the handover: first is no longer asked
    np.testing.assert_array_equal(policy.act_batch(np.zeros((3, 4, 7))), 2.0)
    assert (first.calls, then.calls) == (1, 2)
    with pytest.raises(ValueError, match="steps must be an int >= 0"):
        imitation.Handover(first, then, world, -1)


def test_fit_moves_the_mean_action_to_the_teachers():
    from agents.safe_policy import load_network
    from agents.warm_start import policy_directory

    policy, _ = load_network(policy_directory("pretrained:generalist_2d_stage2"))
    rng = np.random.default_rng(0)
    obs = rng.normal(size=(512, policy.observation_space.shape[0])).astype(np.float32)
    target = np.clip(rng.normal(0.3, 0.2, size=(512, 2)), -1, 1).astype(np.float32)
    demos = imitation.Demonstrations(obs, target, imitation.Counter())
    before = np.mean((imitation.mean_action(policy, obs) - target) ** 2)
    losses = imitation.fit(policy, demos, epochs=30, batch_size=128, learning_rate=1e-3)
    after = np.mean((imitation.mean_action(policy, obs) - target) ** 2)
    assert losses[-1] < losses[0] and after < 0.5 * before


def _grouped(counts: dict[str, int], dim: int = 3) -> imitation.Demonstrations:
    names = tuple(counts)
    groups = np.repeat(np.arange(len(names), dtype=np.int32), list(counts.values()))
    n = len(groups)
    return imitation.Demonstrations(np.zeros((n, dim), np.float32), np.zeros((n, 2), np.float32), imitation.Counter(),
                                    groups, names)


def test_balance_weighs_the_world_groups_from_as_collected_to_alike():
    demos = _grouped({"swarm@100": 900, "swarm@10": 90, "ellipse@25": 10})
    assert imitation.sample_weights(demos, 0.0) is None
    for balance, expected in ((1.0, [1, 1, 1]), (0.5, [30, 90 ** 0.5, 10 ** 0.5])):
        w = imitation.sample_weights(demos, balance)
        assert w.mean() == pytest.approx(1.0)
        totals = np.bincount(demos.groups, weights=w)
        np.testing.assert_allclose(totals / totals.sum(), np.array(expected) / np.sum(expected), rtol=1e-5)


@pytest.mark.parametrize("balance", [-0.1, 1.5, float("nan"), "1", True])
def test_balance_outside_zero_to_one_is_refused_by_name(balance):
    with pytest.raises(ValueError, match=r"balance must be a number in \[0, 1\]"):
        imitation.sample_weights(_grouped({"swarm@25": 4}), balance)


def test_balance_needs_the_samples_groups():
    demos = imitation.Demonstrations(np.zeros((4, 3)), np.zeros((4, 2)), imitation.Counter())
    with pytest.raises(ValueError, match="needs each sample's world group"):
        imitation.sample_weights(demos, 1.0)


def test_near_weight_weighs_the_samples_near_a_neighbour_within_their_groups():
    demos = _grouped({"swarm@100": 900, "swarm@10": 100})
    demos.near = np.zeros(1000, bool)
    demos.near[[0, 1, 900]] = True  # two near samples of the large group, one of the small
    w = imitation.sample_weights(demos, 0.0, near_weight=4.0)
    assert w.mean() == pytest.approx(1.0)
    assert w[0] == pytest.approx(4 * w[2]) and w[900] == pytest.approx(4 * w[901]) and w[2] == pytest.approx(w[901])
    both = imitation.sample_weights(demos, 1.0, near_weight=4.0)  # with balance: four times the group's others
    assert both[900] == pytest.approx(4 * both[901]) and both[0] == pytest.approx(4 * both[2])
    np.testing.assert_allclose(both[901] / both[2], 9.0, rtol=1e-5)  # the groups still weigh alike but for the near ones
    assert imitation.sample_weights(demos, 0.0, near_weight=1.0) is None


@pytest.mark.parametrize("near_weight", [0.5, float("inf"), float("nan"), 1e308, "4", True])
def test_a_near_weight_outside_its_range_or_not_a_number_is_refused_by_name(near_weight):
    demos = _grouped({"swarm@25": 4})
    demos.near = np.ones(4, bool)
    with pytest.raises(ValueError, match=r"near_weight must be a finite number in \[1, 1e\+06\]"):
        imitation.sample_weights(demos, 0.0, near_weight)


def test_near_flags_of_another_length_than_the_samples_are_refused_by_name():
    demos = _grouped({"swarm@25": 4})
    demos.near = np.ones(3, bool)
    with pytest.raises(ValueError, match=r"one flag per sample, shape \(4,\), got \(3,\)"):
        imitation.sample_weights(demos, 0.0, 2.0)


def test_near_weight_needs_the_samples_near_flags():
    with pytest.raises(ValueError, match="needs each sample's near flag"):
        imitation.sample_weights(_grouped({"swarm@25": 4}), 0.0, 2.0)


def test_near_flags_mark_the_living_agents_within_twice_min_distance_of_another():
    from swarm_env.world import World

    world = World(swarm_env.make_config("paper_2d_swarm", n_agents=5), 2)
    world.reset(seed=0)
    d = world.config.min_distance
    world.positions[:] = 0.0
    world.positions[0, :, 0] = [0.0, 1.99 * d, 10 * d, 12.01 * d, 30 * d]  # pairs 0-1 at 1.99 d (near), 2-3 at 2.01 d (not)
    world.positions[1, :, 0] = [0.0, 1.0 * d, 2.5 * d, 20 * d, 21.5 * d]
    world.alive[1, 1] = False  # a dead agent, 1 d from agent 0 and 1.5 d from agent 2, is no neighbour and no sample
    got = imitation.near_flags(world).reshape(2, 5)
    np.testing.assert_array_equal(got, [[True, True, False, False, False], [False, False, False, True, True]])


def test_collect_flags_the_samples_near_a_neighbour_and_adding_keeps_them():
    from agents.world_mix import WorldMixVecEnv

    kwargs = {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 4}
    a = imitation.collect("generalist_2d_long100", kwargs, {}, steps=2, seed=5)
    b = imitation.collect("generalist_2d_long100", kwargs, {}, steps=1, seed=6)
    assert a.near.shape == (len(a.obs),) and a.near.dtype == bool and 0 < a.near.sum() < len(a.obs)
    env = WorldMixVecEnv("generalist_2d_long100", seed=5, env_kwargs=kwargs)  # collect's worlds, at its first step
    env.reset()
    first = np.concatenate([imitation.near_flags(w.world)[w.slot_mask] for w in env.worlds])
    np.testing.assert_array_equal(a.near[:len(first)], first)  # each sample's flag is its own agent's
    both = a + b
    np.testing.assert_array_equal(both.near, np.concatenate([a.near, b.near]))


def test_action_noise_steps_the_worlds_off_the_teachers_path_and_labels_the_states_reached():
    from agents.world_mix import WorldMixVecEnv

    kwargs = {"frame": "gradient_log", "action_scale": 12.0, "action_power": 2.0, "history": 4}
    clean = imitation.collect("generalist_2d_long100", kwargs, {}, steps=3, seed=5)
    noisy = imitation.collect("generalist_2d_long100", kwargs, {}, steps=3, seed=5, action_noise=0.2)
    again = imitation.collect("generalist_2d_long100", kwargs, {}, steps=3, seed=5, action_noise=0.2)
    np.testing.assert_array_equal(noisy.obs, again.obs)  # seeded
    np.testing.assert_array_equal(noisy.actions, again.actions)
    env = WorldMixVecEnv("generalist_2d_long100", seed=5, env_kwargs=kwargs)
    env.reset()
    first = sum(int(w.slot_mask.sum()) for w in env.worlds)
    # the first step is the same state, so the same observations and labels
    np.testing.assert_array_equal(noisy.obs[:first], clean.obs[:first])
    np.testing.assert_array_equal(noisy.actions[:first], clean.actions[:first])
    # then the worlds were stepped by other actions than the labels of the first step
    assert not np.array_equal(noisy.obs[first:2 * first], clean.obs[first:2 * first])
    # and the labels of the second step are the teachers' for the state the noise reached
    teachers: dict[int, tuple] = {}
    rng = np.random.default_rng([5, 1])
    labels = imitation.teacher_actions(env, teachers)
    env.step(np.clip(labels + rng.normal(0.0, 0.2, labels.shape), -1.0, 1.0).astype(np.float32))
    alive = np.concatenate([w.slot_mask for w in env.worlds])
    np.testing.assert_array_equal(noisy.actions[first:2 * first], imitation.teacher_actions(env, teachers)[alive])
    assert np.abs(noisy.actions).max() <= 1.0


@pytest.mark.parametrize("action_noise", [-0.1, 1.5, float("nan"), True, "0.1"])
def test_an_action_noise_outside_its_range_or_not_a_number_is_refused_by_name(action_noise):
    with pytest.raises(ValueError, match="action_noise must be a finite number in \\[0, 1\\]"):
        imitation.collect("generalist_2d_long100", {"frame": "gradient_log"}, {}, steps=1, seed=0, action_noise=action_noise)


def test_adding_demonstrations_keeps_each_samples_group_across_their_name_lists():
    a, b = _grouped({"swarm@10": 2, "gyre@25": 1}), _grouped({"gyre@25": 3, "ellipse@25": 1, "swarm@10": 2})
    both = a + b
    named = [both.group_names[g] for g in both.groups]
    assert named == ["swarm@10"] * 2 + ["gyre@25"] + ["gyre@25"] * 3 + ["ellipse@25"] + ["swarm@10"] * 2


def test_collect_groups_each_sample_by_its_world_and_size():
    from agents.world_mix import get_mixture

    demos = imitation.collect("generalist_2d_long100", {"frame": "gradient_log", "action_scale": 12.0,
                              "action_power": 2.0, "history": 4}, {}, steps=3, seed=5)
    assert len(demos.groups) == len(demos.obs)
    by_label: dict[str, int] = {}
    for kind, count in demos.kinds.items():  # counted apart, by the slots' world kinds
        label = kind.split("/")[0].removesuffix("_long")
        by_label[label] = by_label.get(label, 0) + count
    grouped: dict[str, int] = {}
    for name, count in zip(demos.group_names, np.bincount(demos.groups), strict=True):
        label, _, n = name.partition("@")
        assert int(n) in get_mixture("generalist_2d_long100").sizes
        grouped[label] = grouped.get(label, 0) + int(count)
    assert grouped == by_label


def test_a_balanced_fit_weighs_a_small_group_as_much_as_a_large_one():
    from agents.safe_policy import load_network
    from agents.warm_start import policy_directory

    # the same observations, two groups asking opposite actions: 900 samples ask +0.5, 100 ask -0.5
    rng = np.random.default_rng(1)
    base, _ = load_network(policy_directory("pretrained:generalist_2d_stage2"))
    obs = np.repeat(rng.normal(size=(1, base.observation_space.shape[0])).astype(np.float32), 1000, axis=0)
    demos = imitation.Demonstrations(obs, np.where(np.arange(1000)[:, None] < 900, 0.5, -0.5).astype(np.float32).repeat(2, 1),
                                     imitation.Counter(), (np.arange(1000) >= 900).astype(np.int32), ("big@100", "small@10"))
    means = {}
    for balance in (0.0, 1.0):
        policy, _ = load_network(policy_directory("pretrained:generalist_2d_stage2"))
        imitation.fit(policy, demos, epochs=40, batch_size=250, learning_rate=3e-3, balance=balance)
        means[balance] = imitation.mean_action(policy, obs[:1])[0]
    np.testing.assert_allclose(means[0.0], 0.4, atol=0.05)  # the sample-weighted mean, 0.9 * 0.5 - 0.1 * 0.5
    np.testing.assert_allclose(means[1.0], 0.0, atol=0.05)  # the groups' means, alike


def test_distil_writes_a_run_that_validates_and_warm_starts(tmp_path):
    from agents.policies import load_policy
    from agents.warm_start import checked_warm_start
    from swarm_env.world import World

    out = imitation.distil(tmp_path / "bc", rounds=2, steps=3, epochs=1, threads=1)
    config = json.loads((out / "config.json").read_text())
    record = config["imitation"]
    assert [r["stepped_by"] for r in record["log"]] == ["teachers", "student"]
    assert record["log"][1]["samples"] > record["log"][0]["samples"] > 0
    assert config["warm_start"]["policy"] == "pretrained:generalist_2d_stage2"
    assert checked_warm_start(f"ppo:{out}@last")  # its own weights and JSON, as a warm start reads them
    assert _tensors_differ(out / "last", "pretrained:generalist_2d_stage2")  # the fit moved the start's weights
    assert sorted(p.name for p in (out / "rounds").iterdir()) == ["round_0"]  # the rounds before the last
    assert _tensors_differ(out / "rounds" / "round_0", "pretrained:generalist_2d_stage2")
    assert _tensors_differ(out / "rounds" / "round_0", f"ppo:{out}@last")  # round 1's fit moved them again
    assert record["note"] == imitation.START_RUN_NOTE
    world = World(swarm_env.make_config("paper_2d_swarm"), 1)
    policy = load_policy(out, world.layout, which="last")
    assert policy.act_batch(_reset(world)).shape == (1, 25, 2)
    png = imitation.plot_losses([out], ["seed 0"], tmp_path / "losses.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_distil_steps_every_round_with_its_action_noise_and_records_it(tmp_path):
    from safetensors.torch import load_file

    kwargs = {"rounds": 2, "steps": 2, "epochs": 1, "threads": 1}
    quiet = imitation.distil(tmp_path / "quiet", **kwargs)
    noisy = imitation.distil(tmp_path / "noisy", **kwargs, action_noise=0.2)
    quiet_log = json.loads((quiet / "config.json").read_text())["imitation"]
    noisy_log = json.loads((noisy / "config.json").read_text())["imitation"]
    assert (quiet_log["action_noise"], noisy_log["action_noise"]) == (0.0, 0.2)
    # round 0 (stepped by the teachers) and round 1 (by the student) both see other states
    for stage in ("rounds/round_0", "last"):
        ours, theirs = (load_file(str(run / stage / "policy.safetensors")) for run in (noisy, quiet))
        assert any(not (ours[k] == theirs[k]).all() for k in ours), stage


def test_link_order_fits_the_starts_network_with_its_link_slots_labelled(tmp_path):
    """``--link-order`` fits :func:`agents.encoders.with_link_order`'s copy of the start: the run's
    network reads a one-hot over the four ring slots, its config says so, and it loads and acts."""
    from agents.safe_policy import load_network

    assert imitation.main(["--out", str(tmp_path / "bc"), "--rounds", "1", "--steps", "3", "--epochs", "1",
                           "--link-order", "--threads", "1"]) == 0
    config = json.loads((tmp_path / "bc" / "config.json").read_text())
    assert config["imitation"]["link_order"] is True
    policy, _ = load_network(tmp_path / "bc" / "last")
    fx = policy.features_extractor
    assert fx.link_order and fx.phi[0].in_features == 2 + 2 + 4 + 1


def _tensors_differ(directory, spec) -> bool:
    from safetensors.torch import load_file

    from agents.warm_start import policy_directory

    ours, start = load_file(str(directory / "policy.safetensors")), load_file(str(policy_directory(spec) / "policy.safetensors"))
    return set(ours) == set(start) and any(not (ours[k] == start[k]).all() for k in ours)


def _reset(world):
    world.reset(seed=0)
    return world.observe()


@pytest.mark.parametrize("argv, message", [
    (["--recipe", "generalist_2d_imitation", "--rounds", "2"], "is the whole call; drop --rounds"),
    (["--recipe", "generalist_2d_imitation", "--margin", "lag=4"], "is the whole call; drop --margin\n"),
    (["--recipe", "generalist_2d_imitation", "--link-order"], "is the whole call; drop --link-order\n"),
    (["--rounds", "0"], "rounds must be a positive"),
    (["--learning-rate", "nan", "--rounds", "1"], "learning_rate must be a positive number, got nan"),
    (["--start", "pretrained:nope"], "unknown pretrained policy 'nope'"),
    (["--mixture", "generalist_3d"], "needs a 2D scenario"),
    (["--seed", "-1"], "seed"),
    (["--balance", "2"], "balance must be a number in [0, 1]"),
    (["--near-weight", "0.5"], "near_weight must be a finite number in [1, 1e+06]"),
    (["--recipe", "generalist_2d_imitation", "--approach", "5"], "is the whole call; drop --approach\n"),
    (["--approach", "-2"], "approach must be an int >= 0"),
    (["--action-noise", "2"], "action_noise must be a finite number in [0, 1]"),
    (["--recipe", "generalist_2d_imitation", "--action-noise", "0.1"], "is the whole call; drop --action-noise\n"),
    (["--recipe", "generalist_2d_imitation", "--near-weight", "4"], "is the whole call; drop --near-weight\n"),
    (["--margin", "lgg=3"], "margins name no fault kind ['lgg']"),
    (["--margin", "lag"], "expected FAULT=M"),
    (["--margin", "lag=0.5"], "margin must be a number >= 1"),
])
def test_the_command_refuses_bad_input_by_name_before_it_writes(argv, message, tmp_path, capsys):
    with pytest.raises(SystemExit):
        imitation.main(["--out", str(tmp_path / "bc"), *argv])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "bc").exists()


def test_the_command_refuses_a_start_without_its_runs_config(tmp_path, capsys):
    import shutil

    from agents.warm_start import policy_directory

    bare = tmp_path / "bare"
    bare.mkdir()
    for name in ("policy.json", "policy.safetensors"):
        shutil.copyfile(policy_directory("pretrained:generalist_2d_stage2") / name, bare / name)
    with pytest.raises(SystemExit):
        imitation.main(["--out", str(tmp_path / "bc"), "--start", f"ppo:{bare}"])
    assert "has no config.json of the run that trained it" in capsys.readouterr().err


def test_the_command_refuses_a_run_directory_that_holds_something(tmp_path, capsys):
    (tmp_path / "bc").mkdir()
    (tmp_path / "bc" / "old.csv").write_text("steps\n")
    with pytest.raises(SystemExit):
        imitation.main(["--out", str(tmp_path / "bc"), "--rounds", "1", "--steps", "1"])
    assert "exists and is not an empty directory" in capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "bc").iterdir()) == ["old.csv"]


@pytest.mark.parametrize("name", sorted(imitation.RECIPES))
def test_a_shipped_imitation_model_is_its_recipe_and_acts_on_every_world_of_its_mixture(name):
    from agents import pretrained
    from agents.world_mix import get_mixture, sized_overrides
    from swarm_env.world import World

    config = json.loads((pretrained.directory(name) / "config.json").read_text())
    spec, record = imitation.RECIPES[name], config["imitation"]
    assert config["train_mix"] == spec["mixture"]
    assert {k: record[k] for k in ("rounds", "steps", "epochs", "learning_rate")} == \
        {k: spec[k] for k in ("rounds", "steps", "epochs", "learning_rate")}
    assert record.get("balance", 0.0) == spec.get("balance", 0.0)  # recorded since the balance was added
    assert record.get("margins", {}) == spec.get("margins", {})
    assert record.get("near_weight", 1.0) == spec.get("near_weight", 1.0)  # recorded since the near weight was added
    assert record.get("approach", 0) == spec.get("approach", 0)
    assert record.get("action_noise", 0.0) == spec.get("action_noise", 0.0)  # recorded since the noise was added
    assert record.get("link_order", False) == spec.get("link_order", False)
    start = json.loads((pretrained.directory(spec["start"].partition(":")[2]) / "policy.json").read_text())
    # fitted from the shipped model its recipe names, bit for bit, into other weights
    assert (config["warm_start"]["policy"], config["warm_start"]["weights_sha256"]) == (spec["start"], start["weights_sha256"])
    assert _tensors_differ(pretrained.directory(name), spec["start"])
    mix = get_mixture(spec["mixture"])
    dim = swarm_env.make_config(mix.draws[0].scenario).dim
    assert record["teachers"] == {k: [list(t) for t in v] for k, v in imitation.TEACHERS[dim].items()}
    assert config["env_kwargs"].get("shield") is None  # no shield inside: the teachers' shield was a teacher's
    for draw in mix.draws:
        n = (draw.sizes or mix.sizes)[0]
        world = World(swarm_env.make_config(draw.scenario, **{**sized_overrides(draw.scenario, n), **draw.overrides}), 1)
        world.reset(seed=1)
        v = make_any_policy(f"pretrained:{name}", world).act_batch(world.observe())
        assert v.shape == (1, n, world.config.dim) and np.isfinite(v).all()
