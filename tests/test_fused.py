"""The fused step (one compiled pass per env) against the stage-by-stage path: same numbers."""

from __future__ import annotations

import numpy as np
import pytest

from swarm_env import World, make_config

FUSABLE = [
    ("paper_2d_single", {}),
    ("paper_2d_sparsing", {}),
    ("paper_2d_expanding", {}),
    ("paper_2d_swarm", {}),
    ("paper_2d_swarm", {"proximity_k": 0, "topology": "none"}),
    ("paper_2d_swarm", {"domain_radius": 2.25}),  # agents leave: links close around them
    ("paper_2d_time_varying", {}),
    ("paper_3d_surface", {}),
    ("paper_3d_time_varying", {"domain_radius": 1.3}),
    ("paper_2d_swarm_noisy", {"domain_radius": 2.25}),
    ("paper_2d_swarm_noisy", {"noise_grad": 0.0}),
    ("paper_3d_surface", {"noise_grad": 0.1}),
    ("paper_2d_swarm_failures", {}),
    ("paper_2d_swarm_failures", {"failure_rate": 2.0, "noise_c": 0.01, "domain_radius": 2.25}),
    ("paper_2d_swarm_lag", {}),
    ("paper_3d_surface", {"failure_rate": 1.0, "actuation_lag": 0.03}),
    ("paper_2d_swarm_lossy", {}),
    ("paper_2d_swarm_lossy", {"failure_rate": 2.0, "noise_c": 0.01, "actuation_lag": 0.05}),
    ("paper_3d_surface", {"message_loss": 0.4, "domain_radius": 1.3}),
    # links re-formed every step from the sensed gradient (topology "sensed"): after the kernel
    # on the fused path, inside sensing on the staged one
    ("paper_2d_swarm", {"topology": "sensed"}),
    ("paper_2d_swarm", {"topology": "sensed", "domain_radius": 2.25, "noise_grad": 0.05}),
    ("paper_2d_time_varying", {"topology": "sensed", "link_radius": 0.6}),
    ("paper_2d_swarm_lossy", {"topology": "sensed", "failure_rate": 2.0, "noise_grad": 0.05}),
    # the carried puffs with their level set (the "puffs" schedule), with the options of the gyre
    ("gyre_2d", {}),
    ("random_gyre_2d", {}),
    ("gyre_2d", {"observe_flow": True, "topology": "sensed", "noise_c": 0.01, "noise_grad": 0.05}),
    ("random_gyre_2d", {"message_loss": 0.3, "failure_rate": 2.0, "actuation_lag": 0.05}),
]


def _pair(scenario: str, overrides: dict, num_envs: int = 3) -> tuple[World, World]:
    worlds = []
    for fused in (True, False):
        w = World(make_config(scenario, **{"max_cycles": 100, **overrides}), num_envs)  # truncated from step 100
        w.fused = fused
        w.reset(seed=4)
        worlds.append(w)
    return worlds[0], worlds[1]


def _same_sensing(fused: World, staged: World) -> None:
    """The state, the clock, every row of the sensing and the observation agree to the bit."""
    for key in ("positions", "alive", "t", "steps"):
        np.testing.assert_array_equal(getattr(fused, key), getattr(staged, key))
    np.testing.assert_array_equal(fused.observe(), staged.observe())
    for key in ("prox_idx", "prox_dist", "prox_mask", "relative_error", "link_idx", "link_mask", "sensed_c",
                "sensed_grad_c", "c", "grad_c"):
        np.testing.assert_array_equal(getattr(fused.sensing, key), getattr(staged.sensing, key))
    for key in ("level", "level_grad", "nearest", "distance", "tangent"):
        np.testing.assert_array_equal(getattr(fused.sensing.sample, key), getattr(staged.sensing.sample, key))


@pytest.mark.parametrize(("scenario", "overrides"), FUSABLE)
def test_fused_step_equals_staged(scenario: str, overrides: dict) -> None:
    fused, staged = _pair(scenario, overrides)
    assert fused._fusable, "the scenario should take the fused path"
    _same_sensing(fused, staged)
    rng = np.random.default_rng(0)
    left = 0
    for t in range(120):
        if t == 80:  # a partial reset mid-run, as the vector env does
            for w in (fused, staged):
                w.reset(envs=[1])
            _same_sensing(fused, staged)
        actions = rng.normal(0.0, 4.0, fused.positions.shape)
        if t % 40 == 7:
            actions *= 30.0  # speed clipping
        a, b = fused.step(actions), staged.step(actions.copy())
        _same_sensing(fused, staged)
        np.testing.assert_array_equal(a.rewards, b.rewards)
        for key in ("error", "progress", "collision"):
            np.testing.assert_array_equal(a.terms[key], b.terms[key])
        np.testing.assert_array_equal(a.terminated, b.terminated)
        np.testing.assert_array_equal(a.speed_clipped, b.speed_clipped)
        np.testing.assert_array_equal(a.failed, b.failed)
        np.testing.assert_array_equal(fused.velocity, staged.velocity)
        np.testing.assert_array_equal(a.truncated, b.truncated)
        left += int(a.terminated.sum())
        if t == 60:  # live reward fields change mid-run (as set_attr does): both paths follow
            for w in (fused, staged):
                w.config.w_error, w.config.w_progress, w.config.min_distance = 2.0, 0.5, 0.2
    for key, value in fused.metrics().items():
        np.testing.assert_array_equal(value, staged.metrics()[key])
    if "domain_radius" in overrides:
        assert left > 0, "the scenario was meant to remove agents"


def test_step_results_are_new_arrays_every_step() -> None:
    """What a step returned is not overwritten by the next one (the results are sliced from blocks
    the kernel allocates afresh)."""
    w = World(make_config("paper_2d_swarm"), 2)
    w.reset(seed=0)
    first = w.step(np.ones(w.positions.shape))
    kept = {"rewards": first.rewards.copy(), "c": w.sensing.c.copy(), "tangent": w.sensing.sample.tangent.copy()}
    sensing = w.sensing
    w.step(-3.0 * np.ones(w.positions.shape))
    np.testing.assert_array_equal(first.rewards, kept["rewards"])
    np.testing.assert_array_equal(sensing.c, kept["c"])
    np.testing.assert_array_equal(sensing.sample.tangent, kept["tangent"])
    assert not np.array_equal(w.sensing.c, kept["c"])


def test_curve_and_level_set_targets_take_the_staged_path() -> None:
    """A curve target, and a level set of a bump field (its projection is numpy), go stage by
    stage; the level set of the carried puffs takes the "puffs" schedule."""
    for scenario in ("paper_3d_curve", "random_field_2d", "split_merge_2d"):
        assert not World(make_config(scenario), 1)._fusable, scenario
    assert World(make_config("gyre_2d"), 1)._schedule == "puffs"


def test_observe_twice_gives_equal_arrays_the_caller_owns() -> None:
    w = World(make_config("paper_2d_swarm"), 2)
    w.reset(seed=0)
    w.step(np.ones(w.positions.shape))
    first = w.observe()
    second = w.observe()
    np.testing.assert_array_equal(first, second)
    first[:] = 7.0  # the caller's array: writing to it changes nothing in the world
    np.testing.assert_array_equal(w.observe(), second)


def test_snapshot_restore_after_fused_step() -> None:
    w = World(make_config("paper_2d_swarm"), 2)
    w.reset(seed=0)
    w.step(np.ones(w.positions.shape))
    snap = w.snapshot()
    obs_then = w.observe()
    w.step(-np.ones(w.positions.shape))
    w.restore(snap)
    np.testing.assert_array_equal(w.observe(), obs_then)


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_2d_swarm_noisy", "paper_3d_surface", "random_gyre_2d"])
def test_parallel_and_serial_builds_agree(scenario: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same seed gives the same trajectory whether the envs run on one thread or several."""
    from swarm_env import kernels

    runs = []
    for threshold in (10**12, 0):
        monkeypatch.setattr(kernels.build, "PARALLEL_THRESHOLD", threshold)
        w = World(make_config(scenario), 6)
        w.reset(seed=1)
        rng = np.random.default_rng(2)
        obs = []
        for _ in range(40):
            w.step(rng.normal(0.0, 3.0, w.positions.shape))
            obs.append(w.observe())
        runs.append((w.positions.copy(), np.stack(obs)))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


def test_a_subclass_that_overrides_the_puffs_sensing_goes_stage_by_stage() -> None:
    """The puffs schedule computes what PuffField.evaluate, PuffField.level_set and
    LevelSetTarget.evaluate compute; a subclass overriding one of them takes the staged path,
    so that its override runs."""
    from swarm_env.puffs import PuffField
    from swarm_env.targets import LevelSetTarget
    from swarm_env.world import fused_schedule

    world = World(make_config("gyre_2d"), 1)
    field, target = world.field, world.target
    assert fused_schedule(field, target) == "puffs"

    class Shifted(LevelSetTarget):
        def evaluate(self, field, points, t):
            return super().evaluate(field, points + 0.01, t)

    class Noisy(PuffField):
        def evaluate(self, points, t):
            c, g = super().evaluate(points, t)
            return c + 0.01, g

    assert fused_schedule(field, Shifted(**{f: getattr(target, f) for f in ("c0", "level_scale", "newton_steps", "max_step")})) is None
    noisy = Noisy(field.centres0, field.shapes0, field.weights0, field.flow)
    assert fused_schedule(noisy, target) is None
