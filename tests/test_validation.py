"""Input validation: a bad config, reset argument or action raises an error that names the
parameter and what it must be, before anything changes; valid edge values keep working."""

import math
import warnings

import numpy as np
import pytest

import swarm_env
from swarm_env import World, make_config
from swarm_env.central import CentralEnv
from swarm_env.fields import paper_translation
from swarm_env.world import InvalidActionError

NAN, INF = math.nan, math.inf


# ---------------------------------------------------------------------------- WorldConfig
@pytest.mark.parametrize(
    "name,value",
    [
        ("A0", NAN), ("A0", INF), ("offset", NAN), ("offset", -INF), ("start_radius", NAN), ("start_angle", INF),
("w_error", NAN), ("w_progress", INF), ("w_collision", NAN),
        ("target_radius", INF),
        ("progress_speed", 0.0), ("progress_speed", INF), ("progress_band", 0.0), ("progress_band", NAN),
        ("start_jitter", -0.1), ("start_jitter", NAN), ("start_jitter", INF),
        ("v_max", INF), ("sigma", INF), ("v0", NAN), ("v0", INF),
        # not numbers at all: named, instead of a TypeError from a comparison
        ("dt", "0.01"), ("v_max", "5"), ("sigma", None), ("domain_radius", [4.0]), ("message_loss", "0.1"),
        ("A0", True), ("w_error", False),
    ],
)
def test_float_fields_must_be_real_and_finite(name, value):
    with pytest.raises(ValueError, match=f"^{name} must be"):
        make_config("paper_2d_swarm", **{name: value})


@pytest.mark.parametrize(
    "name,value", [("c0", NAN), ("level_scale", 0.0), ("level_scale", INF), ("level_scale", NAN), ("n_bumps", 0),
                   ("n_bumps", -1), ("n_bumps", 2.0)],
)
def test_fields_of_the_random_field_task(name, value):
    with pytest.raises(ValueError, match=f"^{name} must be"):
        make_config("random_field_2d", **{name: value})


@pytest.mark.parametrize(
    "scenario,name,kind",
    [("paper_2d_swarm", "c0", "target='level_set'"), ("paper_2d_swarm", "n_bumps", "field_kind='random'"),
     ("paper_2d_swarm", "grid_shape", "topology='grid'"), ("paper_3d_surface", "start_points", "start='points'")],
)
def test_a_keyword_of_a_part_the_scenario_does_not_use_names_that_part(scenario, name, kind):
    """Leftover keywords are errors (not silently ignored): the message names the kind that has it."""
    with pytest.raises(TypeError, match=f"^{name!r} is a parameter of .* pass {kind} to use it"):
        make_config(scenario, **{name: 1})


def test_an_unknown_keyword_lists_the_valid_ones():
    with pytest.raises(TypeError, match=r"^unknown keyword\(s\) 'radius' for scenario 'paper_2d_swarm'; valid keywords: .*target_radius"):
        make_config("paper_2d_swarm", radius=3.0)


def test_min_distance_must_be_finite_even_with_unlimited_sensing():
    with pytest.raises(ValueError, match="^min_distance must be"):
        make_config("paper_2d_swarm", sensing_radius=INF, min_distance=INF)


@pytest.mark.parametrize(
    "name,value",
    [
        ("n_agents", "5"), ("n_agents", True), ("dim", 2.0), ("max_cycles", True),
        ("proximity_k", 2.5), ("proximity_k", "4"), ("named_agent", 1.5), ("named_agent", True),
    ],
)
def test_int_fields_must_be_ints_in_range(name, value):
    with pytest.raises(ValueError, match=f"^{name} must be"):
        make_config("paper_2d_swarm", **{name: value})


def test_a_bad_n_agents_override_of_a_points_scenario_is_named():
    with pytest.raises(ValueError, match="^n_agents must be"):
        make_config("paper_2d_sparsing", n_agents="2")


def test_numpy_ints_are_ints():
    config = make_config("paper_2d_swarm", n_agents=np.int64(5), max_cycles=np.int32(20), proximity_k=np.int64(2))
    world = World(config)
    world.reset(seed=0)
    world.step(np.zeros((1, 5, 2)))
    assert np.isfinite(world.observe()).all()


@pytest.mark.parametrize("v0,max_cycles", [(-1.0, 1000), (-0.2, 1000), (-2.0, 100)])
def test_a_shrinking_circle_must_keep_a_positive_radius(v0, max_cycles):
    # R0 = 2: the radius reaches zero at t = 2 / -v0, at or before t = max_cycles * dt
    with pytest.raises(ValueError, match=r"^v0=.*shrinks the target radius .* to zero at t = "):
        make_config("paper_2d_swarm", v0=v0, max_cycles=max_cycles)


def test_a_circle_that_shrinks_but_stays_positive_is_fine():
    make_config("paper_2d_swarm", v0=-0.1)  # radius 2 - 0.1 t > 1 up to t = 10
    make_config("paper_3d_surface", v0=-1.0, max_cycles=50)  # radius 1 - t > 0.5 up to t = 0.5


@pytest.mark.parametrize(
    "schedule,match",
    [
        (((0.01, 3.7),), "entry 0: the agent must be an int"),
        (((0.01, True),), "entry 0: the agent must be an int"),
        (((0.01, 3), (0.02, -1)), "entry 1: the agent must be an int"),
        ((1.0,), r"entry 0 must be a \(time, agent\) pair"),
        (((1.0, 2, 3),), r"entry 0 must be a \(time, agent\) pair"),
        (((NAN, 3),), "entry 0: the time must be a finite number > 0"),
        (((INF, 3),), "entry 0: the time must be a finite number > 0"),
        ((("1", 3),), "entry 0: the time must be a finite number > 0"),
        (((0.0, 3),), "entry 0: the time must be a finite number > 0"),  # would never fire
        (5, "must be a tuple of"),
    ],
)
def test_failure_schedule_entries(schedule, match):
    with pytest.raises(ValueError, match=f"^failure_schedule {match}"):
        make_config("paper_2d_swarm", failure_schedule=schedule)


@pytest.mark.parametrize("shape", [(-5, -5), (5.0, 5.0), (25,), "55", (5, 5, 1), (True, 25)])
def test_grid_shape_must_be_a_pair_of_positive_ints(shape):
    with pytest.raises(ValueError, match=r"^grid_shape must be None or a pair \(ns, nr\) of positive ints"):
        make_config("paper_2d_swarm", topology="grid", grid_shape=shape)


def test_sphere_grid_start_needs_3d_and_a_grid_shape():
    with pytest.raises(ValueError, match="^start 'sphere_grid' needs grid_shape"):
        make_config("paper_3d_curve", start="sphere_grid")
    with pytest.raises(ValueError, match="^start 'sphere_grid' lives in 3D"):
        make_config("paper_2d_swarm", start="sphere_grid", grid_shape=(5, 5))
    with pytest.raises(ValueError, match="^start 'curve' lives in 3D"):
        make_config("paper_2d_swarm", start="curve")


def test_field_motion_must_be_a_field_motion():
    with pytest.raises(ValueError, match="^field_motion must be None or a swarm_env.fields.FieldMotion"):
        make_config("paper_2d_swarm", field_motion="x")
    make_config("paper_2d_swarm", field_motion=paper_translation(0.1, 2))


@pytest.mark.parametrize(
    "points,match",
    [
        (((NAN, 0.5),), "^start_points must be finite numbers; point 0"),
        (((0.3, INF),), "^start_points must be finite numbers; point 0"),
        (((0.3, "0.5"),), "^start_points must be finite numbers; point 0"),
        (((5.0, 0.0),), r"^start_points must lie within domain_radius \(4.0\).*agent 0"),
    ],
)
def test_start_points(points, match):
    with pytest.raises(ValueError, match=match):
        make_config("paper_2d_single", start_points=points)


def test_a_start_ring_outside_the_domain_is_rejected():
    with pytest.raises(ValueError, match=r"^start_radius \(5.0\) must be at most domain_radius \(4.0\)"):
        make_config("paper_2d_swarm", start_radius=5.0)


@pytest.mark.parametrize(
    "overrides",
    [
        {"domain_radius": 1e9, "max_cycles": 10**9},  # the benchmark's
        {"domain_radius": INF},  # no boundary
        {"sensing_radius": INF},  # unlimited range
        {"v_max": 50, "dt": 1, "max_cycles": 5},  # ints for floats
        {"failure_schedule": [[0.05, 3]]},  # JSON lists, as the CLIs pass them
        {"grid_shape": [5, 25], "topology": "grid"},
    ],
)
def test_valid_edge_values_still_run(overrides):
    world = World(make_config("paper_3d_surface" if "grid_shape" in overrides else "paper_2d_swarm", **overrides))
    world.reset(seed=0)
    world.step(np.zeros(world.positions.shape))
    assert np.isfinite(world.observe()).all()


# ---------------------------------------------------------------------------- World
def test_world_needs_a_world_config():
    with pytest.raises(TypeError, match=r"World needs a WorldConfig \(build one with make_config"):
        World("paper_2d_swarm")
    with pytest.raises(ValueError, match="^num_envs must be a positive int"):
        World(make_config("paper_2d_swarm"), num_envs=True)


def _world():
    world = World(make_config("paper_2d_swarm", n_agents=5), num_envs=2)
    world.reset(seed=0)
    world.step(np.ones((2, 5, 2)))
    return world


def _bad_positions(value):
    pos = np.zeros((2, 5, 2))
    pos[1, 3, 0] = value
    return pos


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"positions": _bad_positions(NAN)}, r"^positions must be finite; env 1, agent 3"),
        ({"positions": _bad_positions(INF)}, r"^positions must be finite; env 1, agent 3"),
        ({"positions": _bad_positions(4.5)}, r"^positions must lie within domain_radius \(4.0\).*env 1, agent 3"),
        ({"positions": np.zeros((2, 5, 3))}, r"^positions must have shape \(2, 5, 2\)"),
        ({"positions": np.zeros((2, 5, 2)), "envs": [0]}, r"^positions must have shape \(1, 5, 2\)"),
        ({"positions": np.full((2, 5, 2), "a")}, "^positions must be real numbers"),
        ({"envs": [5]}, r"^envs must be indices of envs 0\.\.1, got \[5\]"),
        ({"envs": [-1]}, r"^envs must be indices of envs 0\.\.1"),
        ({"envs": [True]}, r"^envs as a boolean mask must have shape \(2,\)"),
        ({"envs": [True, False, True]}, r"^envs as a boolean mask must have shape \(2,\)"),
        ({"envs": [0.5]}, "^envs must be None, env indices"),
    ],
)
def test_bad_world_reset_changes_nothing(kwargs, match):
    world = _world()
    before = world.snapshot()
    with pytest.raises(ValueError, match=match):
        world.reset(seed=1, **kwargs)
    after = world.snapshot()
    for key in ("positions", "alive", "t", "steps"):
        np.testing.assert_array_equal(after[key], before[key])
    assert after["rng"].bit_generator.state == before["rng"].bit_generator.state  # not reseeded either


def test_world_reset_with_valid_envs_and_positions():
    world = _world()
    world.reset(envs=np.array([False, True]), positions=np.full((1, 5, 2), 0.5))
    np.testing.assert_array_equal(world.positions[1], 0.5)
    assert world.steps.tolist() == [1, 0]


@pytest.mark.parametrize("method", ["metrics", "state"])
def test_views_before_reset(method):
    world = World(make_config("paper_2d_swarm"))
    with pytest.raises(RuntimeError, match=rf"^{method}\(\) before reset\(\): call reset\(\) first"):
        getattr(world, method)()


def test_huge_actions_with_actuator_lag_move_at_the_speed_limit():
    def displacement(action):
        env = swarm_env.parallel_env("paper_2d_single", v_max=3.0, actuation_lag=0.05)
        env.reset(seed=0)
        x0 = env.positions.copy()
        env.step({"agent_0": np.array(action)})
        return env.positions - x0

    huge = displacement([1e300, 1e300])  # |v| overflows to inf
    np.testing.assert_array_equal(huge, displacement([3e3, 3e3]))
    np.testing.assert_allclose(np.linalg.norm(huge), 0.01 * 0.2 * 3.0)  # lag 0.2 of the clipped command


# ---------------------------------------------------------------------------- adapters
def _parallel():
    return swarm_env.parallel_env("paper_2d_sparsing", max_cycles=5)


def _aec():
    return swarm_env.env("paper_2d_sparsing", max_cycles=5)


def _central():
    return CentralEnv("paper_2d_sparsing", max_cycles=5)


ENVS = pytest.mark.parametrize("make", [_parallel, _aec, _central], ids=["parallel", "aec", "central"])


@ENVS
@pytest.mark.parametrize("options", [0, [], "", ()])
def test_reset_options_must_be_none_or_a_dict(make, options):
    env = make()
    with pytest.raises(ValueError, match="^options must be None or a dict"):
        env.reset(seed=0, options=options)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        env.reset(seed=0, options={})
        env.reset(seed=0, options={"unknown": 1})


@ENVS
def test_start_positions_outside_the_domain(make):
    env = make()
    start = np.full((4, 2), 0.3)
    start[2] = [3.0, 3.0]  # |x| = 4.24 > domain_radius 4
    with pytest.raises(ValueError, match=r"^options\['start_positions'\] must lie within domain_radius \(4.0\).*agent 2"):
        env.reset(seed=0, options={"start_positions": start})
    start[2] = [2.0, 2.0]
    env.reset(seed=0, options={"start_positions": start})


@ENVS
@pytest.mark.parametrize("value", [NAN, INF])
def test_non_finite_start_positions_say_so(make, value):
    env = make()
    start = np.full((4, 2), 0.3)
    start[1, 0] = value
    with pytest.raises(ValueError, match=r"^options\['start_positions'\] must be finite; row 1"):
        env.reset(seed=0, options={"start_positions": start})


@pytest.mark.parametrize("bad", [[True, True], [True, 0.5], [np.True_, 0.0], (False, 1.0)])
def test_a_list_of_bools_is_not_an_action(bad):
    env = _parallel()
    env.reset(seed=0)
    before = env.world.snapshot()
    actions = {a: np.zeros(2, np.float32) for a in env.agents}
    actions["agent_2"] = bad
    with pytest.raises(InvalidActionError, match="^action of agent_2 must be real numbers"):
        env.step(actions)
    np.testing.assert_array_equal(env.world.positions, before["positions"])
    aec = _aec()
    aec.reset(seed=0)
    with pytest.raises(InvalidActionError, match="^action of agent_0 must be real numbers"):
        aec.step(bad)
    central = _central()
    central.reset(seed=0)
    with pytest.raises(InvalidActionError, match="must be real numbers"):
        central.step(list(bad) + [0.0] * 6)


def test_aec_step_before_reset():
    with pytest.raises(InvalidActionError, match=r"^step\(\) before reset\(\): call reset\(\) before step\(\)"):
        swarm_env.env("paper_2d_sparsing").step(np.zeros(2))


@pytest.mark.parametrize("dead_action", [None, np.zeros(2), np.array([np.nan, 0.0])])
def test_aec_action_for_a_finished_agent_is_ignored(dead_action):
    """A done agent's last turn takes None or, as TorchRL's PettingZooWrapper sends, any action,
    which is ignored: the episode ends as with None."""
    env = swarm_env.env("paper_2d_sparsing", max_cycles=1)
    env.reset(seed=0)
    for _ in range(4):
        env.step(np.zeros(2))
    agent = env.agent_selection
    assert env.truncations[agent]
    env.step(dead_action)
    assert agent not in env.agents
    while env.agents:
        env.step(dead_action)
    assert env.agents == []


def test_assigning_a_bad_flat_value_raises_and_changes_nothing():
    """``scenario.w_error = "x"`` (or a value against a rule across parts) is refused when
    assigned, naming the parameter, and the scenario keeps its parts and its flat values."""
    from swarm_env.scenarios import make_config

    config = make_config("paper_2d_swarm")
    parts, flat, changes = config.parts(), config.flat(), config.changes
    for name, value, words in (("w_error", "x", "w_error"), ("dt", -0.01, "dt"), ("n_agents", 0, "n_agents")):
        with pytest.raises(ValueError, match=words):
            setattr(config, name, value)
        assert config.parts() == parts and config.flat() == flat and config.changes == changes
    config.w_error = 2.5  # a good value goes in
    assert config.w_error == 2.5 and config.reward.w_error == 2.5 and config.changes == changes + 1
