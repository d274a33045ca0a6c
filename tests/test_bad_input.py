"""Bad input raises a clear error and leaves the env exactly as it was."""

import numpy as np
import pytest

import swarm_env
from swarm_env import World, make_config


def _env():
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=5, max_cycles=50)
    env.reset(seed=0)
    env.step({a: np.ones(2, np.float32) for a in env.agents})
    return env


def _zero(env):
    return {a: np.zeros(2, np.float32) for a in env.agents}


def _assert_unchanged(env, before):
    after = env.world.snapshot()
    for key in ("positions", "alive", "t", "steps"):
        np.testing.assert_array_equal(after[key], before[key])


@pytest.mark.parametrize(
    "mutate,match",
    [
        (lambda acts: acts.pop("agent_3"), "missing action"),
        (lambda acts: acts.update(agent_99=np.zeros(2)), "unknown agent"),
        (lambda acts: acts.update(agent_0=np.zeros(3)), r"shape \(2,\)"),
        (lambda acts: acts.update(agent_0=np.array([np.nan, 0.0])), "finite"),
        (lambda acts: acts.update(agent_1=np.array([np.inf, 0.0])), "finite"),
        (lambda acts: acts.update(agent_2=np.array(["a", "b"])), "real numbers"),
        (lambda acts: acts.update(agent_2=np.array([True, False])), "real numbers"),
    ],
)
def test_bad_action_dict(mutate, match):
    env = _env()
    before = env.world.snapshot()
    actions = _zero(env)
    mutate(actions)
    with pytest.raises(ValueError, match=match):
        env.step(actions)
    _assert_unchanged(env, before)
    env.step(_zero(env))  # and it keeps working


def _removal():
    """A 5-agent env where agent 0 has just left the domain."""
    env = swarm_env.parallel_env("paper_2d_swarm", n_agents=5, domain_radius=0.5)
    obs, _ = env.reset(seed=0)
    acts = _zero(env)
    acts["agent_0"] = np.array([-50.0, 0.0])
    obs, _, term, _, _ = env.step(acts)
    assert term["agent_0"] and "agent_0" not in env.agents and "agent_0" in obs
    return env, obs


@pytest.mark.parametrize("action", [np.zeros(2), np.array([np.nan, 1.0]), "not an action", None])
def test_action_for_a_removed_agent_is_ignored(action):
    """The loop ``obs, *_ = env.step(policy(obs))`` goes on after a removal: the removed agent's
    action, whatever it is, changes nothing (the step equals one without it)."""
    env, _ = _removal()
    twin, _ = _removal()
    obs, *rest = env.step({**_zero(env), "agent_0": action})
    ref_obs, *ref_rest = twin.step(_zero(twin))
    assert "agent_0" not in obs and obs.keys() == ref_obs.keys()
    for a in obs:
        np.testing.assert_array_equal(obs[a], ref_obs[a])
    assert rest == ref_rest  # rewards, terminations, truncations, infos
    np.testing.assert_array_equal(env.world.positions, twin.world.positions)


def test_feeding_back_the_observations_runs_through_removals():
    """The usual PettingZoo loop, with removals along the way, never raises."""
    env = swarm_env.parallel_env("paper_2d_swarm_failures", max_cycles=400)
    obs, _ = env.reset(seed=0)
    removed = 0
    while env.agents:
        obs, _, term, _, _ = env.step({a: np.full(2, 0.1, np.float32) for a in obs})
        removed += sum(term.values())
    assert removed > 0


@pytest.mark.parametrize(
    "extra,match",
    [({"agent_99": np.zeros(2)}, "unknown agent"), ({"agent_1": np.array([np.nan, 0.0])}, "finite")],
)
def test_removed_agents_do_not_hide_bad_input(extra, match):
    """Beside an ignored action, an unknown name or a living agent's bad value still raises, the
    state unchanged; and so does a living agent's missing action."""
    env, _ = _removal()
    before = env.world.snapshot()
    with pytest.raises(ValueError, match=match):
        env.step({**_zero(env), "agent_0": np.zeros(2), **extra})
    acts = {**_zero(env), "agent_0": np.zeros(2)}
    del acts["agent_2"]
    with pytest.raises(ValueError, match="missing action"):
        env.step(acts)
    _assert_unchanged(env, before)


def test_step_after_the_episode_ended():
    env = swarm_env.parallel_env("paper_2d_single", max_cycles=2)
    env.reset(seed=0)
    env.step(_zero(env))
    env.step(_zero(env))
    assert env.agents == []
    with pytest.raises(ValueError, match="episode is over"):
        env.step({"agent_0": np.zeros(2)})


def test_step_before_reset():
    with pytest.raises(ValueError, match="episode is over"):
        swarm_env.parallel_env("paper_2d_single").step({"agent_0": np.zeros(2)})


def test_unknown_scenario_lists_the_valid_ones():
    with pytest.raises(ValueError, match="paper_2d_swarm"):
        swarm_env.parallel_env("paper_9d")


def test_unknown_keyword_lists_the_valid_ones():
    with pytest.raises(TypeError, match="n_agents"):
        swarm_env.parallel_env("paper_2d_swarm", n_agent=3)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"dt": 0.0}, "dt must be"),
        ({"dt": -0.01}, "dt must be"),
        ({"dt": float("nan")}, "dt must be"),
        ({"max_cycles": 0}, "max_cycles must be"),
        ({"max_cycles": 2.5}, "max_cycles must be"),
        ({"n_agents": 0}, "n_agents must be"),
        ({"v_max": -1.0}, "v_max must be"),
        ({"target": "square"}, "target must be"),
    ],
)
def test_bad_config(kwargs, match):
    with pytest.raises(ValueError, match=match):
        make_config("paper_2d_swarm", **kwargs)


def test_bad_array_to_the_world():
    world = World(make_config("paper_2d_swarm"), num_envs=2)
    world.reset(seed=0)
    before = world.snapshot()
    with pytest.raises(ValueError, match=r"shape \(2, 25, 2\)"):
        world.step(np.zeros((2, 25, 3)))
    bad = np.zeros((2, 25, 2))
    bad[1, 7, 0] = np.nan
    with pytest.raises(ValueError, match="env 1, agent 7"):
        world.step(bad)
    np.testing.assert_array_equal(world.positions, before["positions"])


def test_bad_reset_option():
    env = swarm_env.parallel_env("paper_2d_single")
    with pytest.raises(ValueError, match=r"shape \(1, 2\)"):
        env.reset(options={"start_positions": [[0.0, 0.0, 0.0]]})
    obs, _ = env.reset(options={"start_positions": [[1.0, 1.0]]})
    np.testing.assert_allclose(env.positions, [[1.0, 1.0]])


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_all_finite_finds_one_bad_entry_anywhere(dtype, bad):
    """The compiled check behind every action check: one NaN or infinity in any place, in a
    contiguous array or a strided view, is found; the largest finite values pass."""
    from swarm_env.kernels import all_finite

    values = np.full((7, 5, 3), np.finfo(dtype).max, dtype=dtype)
    values[::2] *= -1
    assert all_finite(values) and all_finite(values[:, ::2])
    for where in [(0, 0, 0), (3, 2, 1), (6, 4, 2)]:
        probe = values.copy()
        probe[where] = bad
        assert not all_finite(probe)
        assert all_finite(probe[:, ::2]) == (where[1] % 2 == 1)
