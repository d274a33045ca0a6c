"""PettingZoo's own checkers on every scenario, and the registries."""

import gymnasium
import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, render_test, seed_test, state_test

import swarm_env
from swarm_env import boundary_v1

SCENARIOS = swarm_env.list_scenarios()


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_parallel_api(scenario):
    parallel_api_test(swarm_env.parallel_env(scenario, max_cycles=30), num_cycles=40)


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_aec_api(scenario):
    api_test(swarm_env.env(scenario, max_cycles=10), num_cycles=12)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "random_field_2d", "paper_3d_curve"])
def test_seed(scenario):
    seed_test(lambda **kw: swarm_env.env(scenario, max_cycles=20, start_jitter=0.05, **kw), num_cycles=20)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_3d_surface"])
def test_state(scenario):
    env = swarm_env.parallel_env(scenario, max_cycles=10)
    aec = swarm_env.env(scenario, max_cycles=10)
    state_test(aec, env, num_cycles=10)


def test_render():
    render_test(lambda render_mode=None: swarm_env.env("paper_2d_swarm", render_mode=render_mode, max_cycles=5))


def test_max_cycles():
    max_cycles_test(boundary_v1)


def test_registries():
    env = pettingzoo.make("parallel", "swarm_env/Boundary-v3", scenario="paper_2d_single", max_cycles=7)
    assert env.possible_agents == ["agent_0"]
    obs, _ = env.reset(seed=0)
    assert obs["agent_0"].shape == env.observation_space("agent_0").shape
    aec = pettingzoo.make("aec", "swarm_env/Boundary-v3", scenario="paper_2d_single")
    aec.reset(seed=0)
    central = gymnasium.make("swarm_env/BoundaryCentral-v3", scenario="paper_2d_sparsing")
    obs, _ = central.reset(seed=0)
    assert obs.shape == (4 * env.observation_space("agent_0").shape[0],)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_3d_surface"])
def test_rgb_render_is_an_image(scenario):
    env = swarm_env.parallel_env(scenario, render_mode="rgb_array", max_cycles=3)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 0  # something was drawn
    env.close()


@pytest.mark.parametrize("api,old", [("parallel", "swarm_env/Boundary-v2"), ("aec", "swarm_env/Boundary-v1"),
                                     ("parallel", "swarm_env/Boundary-v0")])
def test_a_retired_env_id_names_what_changed_and_the_id_to_use(api, old):
    from swarm_env.versions import RetiredVersionError

    with pytest.raises(RetiredVersionError, match=r"is retired \(.*gyre_2d-v1.*\); use swarm_env/Boundary-v3$"):
        pettingzoo.make(api, old, scenario="paper_2d_single")
    for central in ("swarm_env/BoundaryCentral-v1", "swarm_env/BoundaryCentral-v2"):
        with pytest.raises(RetiredVersionError, match=r"use swarm_env/BoundaryCentral-v3$"):
            gymnasium.make(central, scenario="paper_2d_single")
