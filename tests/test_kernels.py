"""The kernel package's own contracts: named slots, the stages the two schedules share, the cache names."""

from __future__ import annotations

import numpy as np

from swarm_env import make_config
from swarm_env.kernels import (
    BLOCK,
    PARAM,
    ObservationBlocks,
    StepParams,
    build,
    sensing,
    sensor_noise,
    step_params,
    terminate,
)
from swarm_env.observations import BLOCKS, block_offsets


def test_step_params_hold_each_config_field_in_its_named_slot() -> None:
    cfg = make_config("paper_2d_swarm", w_error=2.5, min_distance=0.125, max_cycles=77)
    params = step_params(cfg, offset=0.75)
    for name in StepParams._fields:
        want = 0.75 if name == "offset" else getattr(cfg, name)
        assert params[getattr(PARAM, name)] == want, name


def test_block_offsets_follow_the_layout_by_name() -> None:
    """Every block of the richest layout (grid links with ages, curve, proximity) sits at its named
    slot; a layout without them has -1 there."""
    full = make_config("paper_3d_curve", topology="grid", grid_shape=(2, 7), message_loss=0.2).observation_layout()
    assert tuple(full) == BLOCKS == ObservationBlocks._fields  # every block present, in the declared order
    offsets = block_offsets(full)
    for name in BLOCKS:
        assert offsets[getattr(BLOCK, name)] == full[name].start, name
    bare = block_offsets(make_config("paper_2d_single", proximity_k=0).observation_layout())
    assert (bare[BLOCK.C], bare[BLOCK.grad_C], bare[BLOCK.C0], bare[BLOCK.grad_C0]) == (0, 1, 3, 4)
    for name in ("link_rel", "link_age", "curve_offset", "proximity_mask"):
        assert bare[getattr(BLOCK, name)] == -1, name


def test_terminate_removes_who_left_and_who_failed_alive_and_inside() -> None:
    alive = np.array([[True, True, True, False]])
    outside = np.array([[True, False, False, False]])
    fail = np.array([[True, True, False, True]])  # agent 0 left anyway, agent 3 is dead already
    was_alive, failed, removed = terminate(alive, outside, fail)
    np.testing.assert_array_equal(was_alive, [[True, True, True, False]])
    np.testing.assert_array_equal(failed, [[False, True, False, False]])
    np.testing.assert_array_equal(outside, [[True, True, False, False]])
    np.testing.assert_array_equal(alive, [[False, False, True, False]])
    assert removed == 2
    alive = np.ones((1, 3), bool)
    _, failed, removed = terminate(alive, np.zeros((1, 3), bool), None)
    assert removed == 0 and not failed.any() and alive.all()


def test_sensor_noise_adds_only_what_is_given() -> None:
    rng = np.random.default_rng(0)
    c, g = rng.normal(size=(2, 5)), rng.normal(size=(2, 5, 3))
    noise_c = rng.normal(size=(2, 5))
    sensed_c, sensed_g = sensor_noise(c, g, noise_c, None)
    np.testing.assert_array_equal(sensed_c, c + noise_c)
    assert sensed_g is g
    sensed_c, sensed_g = sensor_noise(c, g, None, None)
    assert sensed_c is c and sensed_g is g


def test_cached_kernels_are_named_after_the_package_source() -> None:
    """numba's cache checks only a kernel's own file; the digest in every name makes an edit of any
    stage recompile the schedules that inline it."""
    assert len(build.DIGEST) == 12
    assert sensing._sense_env.py_func.__name__.endswith(build.DIGEST)
    assert sensing._bump_field_parallel.py_func.__name__.endswith(build.DIGEST)
