"""The episode loop (:mod:`swarm_env.episodes`) that evaluation, the reproduction and the demo share."""

from __future__ import annotations

import numpy as np
import pytest

from baselines import RandomPolicy, make_policy
from swarm_env.episodes import Episodes, PolicyPerEnv, run_episodes
from swarm_env.scenarios import make_config
from swarm_env.world import InvalidActionError, World


class Constant:
    """Every agent commands the same velocity."""

    def __init__(self, velocity) -> None:
        self.velocity = np.asarray(velocity, dtype=float)

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.velocity, obs.shape[:-1] + self.velocity.shape).copy()


def test_the_record_is_the_world_step_by_step():
    """The loop's record against a loop written out here: same positions, errors, rewards and
    metrics, bit for bit, from the same seed."""
    config = make_config("paper_2d_swarm", n_agents=8)
    world = World(config, num_envs=2)
    run = run_episodes(world, make_policy("snake", world), seed=3, steps=15)

    by_hand = World(config, num_envs=2)
    by_hand.reset(seed=3)
    law = make_policy("snake", by_hand)
    positions, errors, rewards = [by_hand.positions.copy()], [by_hand.sensing.relative_error.copy()], []
    for _ in range(15):
        rewards.append(by_hand.step(law.act_batch(by_hand.observe())).rewards.copy())
        positions.append(by_hand.positions.copy())
        errors.append(by_hand.sensing.relative_error.copy())
    assert isinstance(run, Episodes) and run.steps == 15
    np.testing.assert_array_equal(run.positions, np.stack(positions))
    np.testing.assert_array_equal(run.relative_error, np.stack(errors))
    np.testing.assert_array_equal(run.rewards, np.stack(rewards))
    np.testing.assert_allclose(run.t, np.arange(16)[:, None] * config.dt * np.ones(2), rtol=1e-12)
    for key, value in by_hand.metrics().items():
        np.testing.assert_array_equal(run.metrics[key][-1], value, err_msg=key)
    assert run.metrics["alive"].shape == (16, 2) and run.tangent.shape == (16, 2, 8, 2)
    assert run.actions.shape == (15, 2, 8, 2) and run.speed_clipped.shape == (15, 2, 8)
    assert run.world is world


def test_dead_agents_get_no_command_and_the_run_stops_when_all_have_left():
    """Random walkers leave the domain: from then on their commands are zero, and the loop ends
    at the step the last one leaves."""
    config = make_config("paper_2d_swarm", n_agents=6, domain_radius=1.0)
    world = World(config, num_envs=2)
    run = run_episodes(world, RandomPolicy(world.layout, 2, v_max=config.v_max, seed=0), seed=0)
    assert run.steps < config.max_cycles
    assert not run.alive[-1].any() and run.alive[-2].any()
    dead = ~run.alive[:-1]
    assert dead.any()
    assert np.all(run.actions[dead] == 0.0)
    assert np.all(np.linalg.norm(run.actions[~dead], axis=-1) > 0.0)
    np.testing.assert_array_equal(run.metrics["alive"], run.alive.sum(axis=-1))


def test_one_policy_per_env():
    """``PolicyPerEnv``: env 0 stands still, env 1 drifts along x, each from its own observations."""
    config = make_config("paper_2d_swarm", n_agents=5)
    world = World(config, num_envs=2)
    run = run_episodes(world, PolicyPerEnv([Constant([0.0, 0.0]), Constant([1.0, 0.0])]), seed=0, steps=4)
    np.testing.assert_array_equal(run.positions[:, 0], np.broadcast_to(run.positions[0, 0], run.positions[:, 0].shape))
    np.testing.assert_allclose(run.positions[-1, 1] - run.positions[0, 1], [[4 * config.dt, 0.0]] * 5, atol=1e-12)
    with pytest.raises(ValueError, match="observations of 2 envs for 3 policies"):
        run_episodes(world, PolicyPerEnv([Constant([0.0, 0.0])] * 3), seed=0, steps=1)
    with pytest.raises(ValueError, match="at least one policy"):
        PolicyPerEnv([])


def test_the_step_hook_sees_every_step():
    config = make_config("paper_2d_swarm", n_agents=4)
    world = World(config, num_envs=3)
    seen = []
    run = run_episodes(world, Constant([0.5, 0.0]), seed=0, steps=7, on_step=lambda r, alive: seen.append((r, alive)))
    assert len(seen) == 7
    for k, (result, was_alive) in enumerate(seen):
        np.testing.assert_array_equal(result.rewards, run.rewards[k])
        np.testing.assert_array_equal(was_alive, run.alive[k])


@pytest.mark.parametrize("steps", [0, -2, 1.5, True, "10"])
def test_a_bad_step_count_is_refused_before_the_reset(steps):
    world = World(make_config("paper_2d_swarm", n_agents=4), num_envs=1)
    world.reset(seed=5)
    before = world.positions.copy()
    with pytest.raises(ValueError, match=rf"steps must be a positive int or None.*got {steps!r}"):
        run_episodes(world, Constant([0.0, 0.0]), seed=0, steps=steps)
    np.testing.assert_array_equal(world.positions, before)


def test_a_policy_of_the_wrong_shape_is_named_not_broadcast():
    """(N, dim) for a one-env world would broadcast against the alive mask; the world's check names it."""
    world = World(make_config("paper_2d_swarm", n_agents=4), num_envs=1)

    class Flat:
        def act_batch(self, obs):
            return np.zeros((4, 2))

    with pytest.raises(InvalidActionError, match=r"shape \(1, 4, 2\)"):
        run_episodes(world, Flat(), seed=0, steps=2)
