"""The training-only closing-speed term (:mod:`agents.closing`)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents import train as train_mod
from agents.closing import ClosingPenalty, checked_closing_penalty
from agents.world_mix import Draw, Mixture, WorldMixVecEnv
from swarm_cli import main
from swarm_env.vector import BoundaryVecEnv

TWO = {"n_agents": 2, "frame": "world", "action_scale": 10.0}


def _pair(max_cycles: int = 50, weight: float = 2.0, x: tuple[float, float] = (1.8, 2.2),
          **overrides: float) -> tuple[BoundaryVecEnv, ClosingPenalty]:
    """The same two-agent world, bare and wrapped, with the agents at ``x`` on the x axis."""
    kw = {**TWO, "max_cycles": max_cycles, **overrides}
    plain = BoundaryVecEnv("paper_2d_swarm", num_envs=1, **kw)
    wrapped = ClosingPenalty(BoundaryVecEnv("paper_2d_swarm", num_envs=1, **kw), weight)
    for env in (plain, wrapped):
        env.reset()
    for world in (plain.world, wrapped.venv.world):
        world.reset(positions=np.array([[[x[0], 0.0], [x[1], 0.0]]]))
    return plain, wrapped


@pytest.mark.parametrize(("speed", "risk"), [
    (1.0, 1.0),  # each moves 0.1: 0.4 apart -> 0.2, closing 0.2 a step, gap 0.15: touch within 3 steps
    (0.1, 0.06 / 0.33),  # each moves 0.01: 0.4 -> 0.38, closing 0.02, gap 0.33: 3 * 0.02 / 0.33
    (-0.5, 0.0),  # moving apart pays nothing
])
def test_the_term_is_the_weight_times_the_time_to_collision_risk_worked_by_hand(speed, risk):
    plain, wrapped = _pair()
    actions = np.array([[speed, 0.0], [-speed, 0.0]], np.float32)
    _, r_plain, _, _ = plain.step(actions)
    _, r_wrapped, _, _ = wrapped.step(actions)
    np.testing.assert_allclose(r_wrapped - r_plain, [-2.0 * risk, -2.0 * risk], atol=1e-5)


def test_the_last_step_of_an_episode_pays_nothing():
    # 3 apart: the next episode's start, a ring of radius 0.2 (0.4 apart, within the sensing
    # radius), would read as closing 2.6 in a step
    plain, wrapped = _pair(max_cycles=1, x=(-1.5, 1.5), start_radius=0.2)
    actions = np.array([[1.0, 0.0], [-1.0, 0.0]], np.float32)
    _, r_plain, done, _ = plain.step(actions)
    _, r_wrapped, _, _ = wrapped.step(actions)
    assert done.all()
    np.testing.assert_array_equal(r_wrapped, r_plain)


def test_each_pair_is_its_own_agents_within_sensing_range_and_the_horizon_scales_it():
    """Two envs of 3 agents, horizon 2: in env 0 agents 0 and 2 close (agent 1 apart), in env 1
    agents 1 and 2 close from beyond the sensing radius (0.5) to within it, and agent 2 closes on
    agent 0 from 1.2 to 1.0 (out of range): only in-range closing pairs pay, each its own agents."""
    kw = {"n_agents": 3, "frame": "world", "action_scale": 10.0}
    plain = BoundaryVecEnv("paper_2d_swarm", num_envs=2, **kw)
    wrapped = ClosingPenalty(BoundaryVecEnv("paper_2d_swarm", num_envs=2, **kw), 1.0, horizon=2)
    start = np.array([[[1.0, 0.0], [-1.0, 0.0], [1.3, 0.0]],
                      [[0.4, 1.0], [1.0, 1.0], [1.6, 1.0]]])
    for env, world in ((plain, plain.world), (wrapped, wrapped.venv.world)):
        env.reset()
        world.reset(positions=start)
    actions = np.zeros((6, 2), np.float32)
    actions[0], actions[2] = (0.5, 0.0), (-0.5, 0.0)  # env 0: 0.3 -> 0.2 apart
    actions[4], actions[5] = (1.0, 0.0), (-1.0, 0.0)  # env 1: 0.6 -> 0.4 apart; agent 0 to agent 2: 1.2 -> 1.0
    _, r_plain, _, _ = plain.step(actions)
    _, r_wrapped, _, _ = wrapped.step(actions)
    near = min(2 * 0.1 / (0.2 - 0.05), 1.0)  # closing 0.1, gap 0.15, horizon 2: clipped to 1
    mid = 2 * 0.2 / (0.4 - 0.05)  # closing 0.2, gap 0.35: 1.14, clipped to 1
    assert near == 1.0 and mid > 1.0
    np.testing.assert_allclose(r_wrapped - r_plain, [-1.0, 0.0, -1.0, 0.0, -1.0, -1.0], atol=1e-5)
    # slower: env 0's pair pays in proportion to the horizon; env 1's ends 0.58 apart, out of range
    for world in (plain.world, wrapped.venv.world):
        world.reset(positions=start)
    actions[:] = 0
    actions[0], actions[2] = (0.05, 0.0), (-0.05, 0.0)  # env 0: 0.3 -> 0.29, closing 0.01, gap 0.24
    actions[4], actions[5] = (0.1, 0.0), (-0.1, 0.0)  # env 1: 0.6 -> 0.58, beyond the sensing radius
    _, r_plain, _, _ = plain.step(actions)
    _, r_wrapped, _, _ = wrapped.step(actions)
    slow = 2 * 0.01 / (0.29 - 0.05)
    np.testing.assert_allclose(r_wrapped - r_plain, [-slow, 0.0, -slow, 0.0, 0.0, 0.0], atol=1e-5)


def test_a_mixture_pays_the_term_in_every_slot_and_keeps_its_observations():
    mix = Mixture("two", (4, 6), (Draw("swarm", "paper_2d_swarm", {"max_cycles": 8}),), ("clean", "failures"), ())
    kwargs = {"frame": "gradient_log", "action_scale": 12.0}
    plain, wrapped = WorldMixVecEnv(mix, seed=1, env_kwargs=kwargs), ClosingPenalty(WorldMixVecEnv(mix, seed=1, env_kwargs=kwargs), 5.0)
    np.testing.assert_array_equal(plain.reset(), wrapped.reset())
    rng = np.random.default_rng(0)
    paid = 0.0
    for _ in range(20):
        actions = rng.uniform(-1, 1, (10, 2)).astype(np.float32)
        o1, r1, d1, _ = plain.step(actions)
        o2, r2, d2, _ = wrapped.step(actions)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(d1, d2)
        assert (r2 <= r1 + 1e-6).all() and (r1 - r2 <= 5.0 + 1e-5).all()
        paid += float((r1 - r2).sum())
    assert paid > 0


def test_bad_settings_are_refused_by_name_and_a_run_records_the_term():
    for bad, match in [({"weight": 0}, r"closing_penalty\['weight'\] must be a positive"),
                       ({"weight": 1, "horizon": float("nan")}, r"\['horizon'\] must be a positive finite"),
                       ({"weight": 1, "speed": 2}, r"takes 'weight' and 'horizon', got \['speed'\]"),
                       ({}, r"\['weight'\] must be a positive finite number, got None"),
                       (2.0, "must be a mapping")]:
        with pytest.raises(ValueError, match=match):
            checked_closing_penalty(bad)
    with pytest.raises(TypeError, match="wraps a BoundaryVecEnv or a MixVecEnv, got"):
        ClosingPenalty(object(), 1.0)
    config = train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {}, None, {"frame": "gradient_log"}, 1, 1, 1, 1,
                                    closing_penalty={"weight": 2})
    assert config["closing_penalty"] == {"weight": 2.0, "horizon": 3.0}
    venv = train_mod.make_vec_env(config)
    assert isinstance(venv.venv, ClosingPenalty) and venv.venv.weight == 2.0
    assert "closing_penalty" not in train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {}, None, None, 1, 1, 1, 1)


def test_the_command_line_trains_with_the_term_and_records_it(tmp_path):
    out = tmp_path / "run"
    main(["train", "--num-envs", "1", "--total-steps", "80", "--eval-episodes", "1", "--eval-steps", "5",
          "--hp", "n_steps=16", "--hp", "batch_size=80", "-o", "n_agents=5", "--no-progress-bar",
          "--closing-penalty", "2.5", "--out", str(out)])
    config = json.loads((out / "config.json").read_text())
    assert config["closing_penalty"] == {"weight": 2.5, "horizon": 3.0} and config["finished"]["steps"] >= 80
