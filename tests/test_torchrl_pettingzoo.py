"""TorchRL's own PettingZoo wrapper (``torchrl.envs.libs.pettingzoo.PettingZooWrapper``) over
``swarm_env.parallel_env`` and ``swarm_env.env``, checked with TorchRL's ``check_env_specs``.

Skipped when TorchRL is not installed (``pip install -e ".[benchmarl]"``).
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("torchrl")

from torchrl.envs.libs.pettingzoo import PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import swarm_env  # noqa: E402


def _wrap(env, use_mask: bool, **kwargs) -> PettingZooWrapper:
    with warnings.catch_warnings():  # "tested with PettingZoo 1.24.3": we test it here
        warnings.simplefilter("ignore", UserWarning)
        return PettingZooWrapper(env=env, use_mask=use_mask, return_state=True, **kwargs)


def _tight(scenario: str, **overrides) -> dict:
    """Overrides with a domain just wider than the start, so random actions remove agents."""
    probe = swarm_env.parallel_env(scenario, **overrides)
    probe.reset(seed=0)
    return {**overrides, "domain_radius": 1.05 * float(np.linalg.norm(probe.positions, axis=1).max())}


@pytest.mark.parametrize("use_mask", [True, False])
@pytest.mark.parametrize("scenario", swarm_env.list_scenarios())
def test_parallel_env_through_torchrl(scenario, use_mask):
    """Specs check out and a rollout runs, info keys included, on every scenario."""
    env = _wrap(swarm_env.parallel_env(scenario, max_cycles=20), use_mask)
    check_env_specs(env, seed=0)
    td = env.rollout(25, break_when_any_done=False)  # through one reset
    group = next(iter(env.group_map))
    info = td["next", group, "info"]
    assert set(info.keys()) == {"relative_error", "distance_to_boundary", "reward_error", "reward_progress",
                                "reward_collision", "speed_clipped", "failed"}
    assert (info["reward_error"] != 0).any()  # the step's terms are carried, not the reset's zeros
    assert td["next", "done"].any()  # an episode ended (truncated, or an agent left) and the env reset
    n = swarm_env.parallel_env(scenario).config.n_agents
    assert td["next", group, "observation"].shape[:2] == (25, n)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_2d_swarm_failures", "paper_3d_surface"])
def test_parallel_env_through_torchrl_with_removals(scenario):
    """With agents removed mid-episode, ``use_mask=True`` masks them out and the episode goes on
    (``done_on_any=False``: it ends when every agent is done). TorchRL sends actions for every
    possible agent, and the env ignores the removed ones'."""
    env = _wrap(swarm_env.parallel_env(scenario, **_tight(scenario, max_cycles=40)), use_mask=True, done_on_any=False)
    check_env_specs(env, seed=0)
    td = env.rollout(40, break_when_any_done=False)
    group = next(iter(env.group_map))
    mask = td[group, "mask"]  # who was in the episode when the action was taken
    assert mask[0].all() and (~mask).any()  # everyone at the start, then agents were removed
    # an agent removed in an earlier step earns nothing and stays removed until the reset
    assert (td["next", group, "reward"][~mask] == 0).all()
    assert (td["next", group, "observation"][~mask] == 0).all()


@pytest.mark.parametrize("scenario", swarm_env.list_scenarios())
def test_aec_env_through_torchrl(scenario):
    """The AEC version on every scenario (TorchRL needs ``use_mask=True`` for AEC envs). One
    episode of 2 cycles, to its truncation, where no agent leaves. The 125-agent grids are cut to
    a 3 x 4 grid (TorchRL's AEC step costs O(N) per agent)."""
    small = {"n_agents": 12, "grid_shape": (3, 4), "named_agent": 0} if "3d_s" in scenario or "3d_t" in scenario else {}
    env = _wrap(swarm_env.env(scenario, max_cycles=2, **small), use_mask=True)
    check_env_specs(env, seed=0)
    n = len(env.possible_agents)
    td = env.rollout(2 * n + 3, break_when_any_done=False)
    assert td["next", "done"].any()


def test_aec_without_mask_is_refused_by_torchrl():
    with pytest.raises(ValueError, match="use_mask=True"):
        _wrap(swarm_env.env("paper_2d_single"), use_mask=False)


@pytest.mark.xfail(strict=True, raises=KeyError, reason=(
    "TorchRL 0.11's AEC step reads env.rewards of every possible agent, but PettingZoo's AEC "
    "contract drops a removed agent from env.rewards after its dead step; the parallel env works"
))
def test_aec_env_through_torchrl_with_removals():
    env = _wrap(swarm_env.env("paper_2d_swarm", **_tight("paper_2d_swarm", n_agents=6, max_cycles=40)), use_mask=True)
    env.rollout(200, break_when_any_done=False)
