"""Scenarios composed of parts: the flat keywords, the kind selectors, a part's own observation
block, and the ellipse added in one file (docs/guides/adding.md)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import swarm_env
from baselines import make_policy
from swarm_env import World, make_config
from swarm_env.fields import paper_field, paper_translation
from swarm_env.parts import GridLinks, Proximity, SphereGridStart
from swarm_env.scenarios.ellipse import EllipseTarget
from swarm_env.targets import CircleTarget

ROOT = Path(__file__).resolve().parents[1]


def _readme_section(title: str) -> str:
    """The walk-through, which moved from the README to the site's guide (docs/guides/adding.md):
    the page up to its next section."""
    assert title == "Adding a scenario"
    text = (ROOT / "docs" / "guides" / "adding.md").read_text()
    return text[: text.index("\n## ")]


# ---------------------------------------------------------------------------- flat keywords
def test_a_flat_keyword_goes_to_every_part_that_has_it():
    config = make_config("paper_3d_surface", n_agents=100, grid_shape=(4, 25))
    assert isinstance(config.topology, GridLinks) and config.topology.grid_shape == (4, 25)
    assert isinstance(config.start, SphereGridStart) and config.start.grid_shape == (4, 25)
    world = World(config)
    world.reset(seed=0)
    assert world.positions.shape == (1, 100, 3)


def test_a_selector_swaps_the_kind_and_keeps_the_shared_fields():
    config = make_config("paper_2d_swarm", start="points", start_points=((0.1, 0.2),) * 25, target="level_set", c0=0.1)
    assert config.target.kind == "level_set" and config.target.c0 == 0.1
    assert "target_radius" not in config.target.params() and not hasattr(config, "target_radius")
    assert config.c0 == 0.1 and config.field_kind == "paper"  # the flat view follows the parts
    assert config.start.kind == "points" and config.start.start_jitter == 0.0
    back = make_config(config, target="circle", target_radius=2.5)
    assert isinstance(back.target, CircleTarget) and back.target.target_radius == 2.5


def test_flat_reads_and_assignments():
    config = make_config("paper_2d_swarm")
    assert (config.v_max, config.proximity_k, config.field_kind, config.target.kind) == (50.0, 4, "paper", "circle")
    before = config.changes
    config.w_error = 3.0
    assert config.reward.w_error == 3.0 and config.changes == before + 1
    with pytest.raises(TypeError, match="'c0' is a parameter of target 'level_set'"):
        config.c0 = 0.2


def test_flat_round_trip():
    config = make_config("paper_3d_curve", A0=0.1, noise_c=0.01)
    flat = config.flat()
    rebuilt = make_config(flat.pop("name"), **flat)
    assert rebuilt.parts() == config.parts()


def test_parts_are_checked_by_their_own_rules():
    with pytest.raises(ValueError, match="^semi_minor must be a positive finite number"):
        make_config("ellipse_2d", semi_minor=-1.0)
    with pytest.raises(ValueError, match=r"^semi_minor \(1.5\) must be at most semi_major \(1.0\)"):
        make_config("ellipse_2d", semi_major=1.0)
    with pytest.raises(ValueError, match="^target 'ellipse' lives in 2D, but dim=3"):
        make_config("paper_3d_surface", target="ellipse")


# ---------------------------------------------------------------------------- a part's own block
@dataclasses.dataclass(frozen=True)
class _ProximityAndClock(Proximity):
    """A sensing part that also observes the time (a block the compiled fill does not know)."""

    def obs_blocks(self, scenario):
        return super().obs_blocks(scenario) + [("clock", 1)]

    def observe(self, world):
        return {"clock": np.broadcast_to(world.t[:, None, None], (world.num_envs, world.n_agents, 1))}


@pytest.mark.parametrize("fused", [True, False])
def test_a_part_adds_an_observation_block_in_one_place(fused):
    config = make_config("paper_2d_swarm_failures", failure_schedule=((0.02, 3),))
    config.sensing = _ProximityAndClock()
    world = World(config, num_envs=2)
    world.fused = fused
    plain = World(make_config("paper_2d_swarm_failures", failure_schedule=((0.02, 3),)), num_envs=2)
    world.reset(seed=1)
    plain.reset(seed=1)
    assert list(world.layout)[-1] == "clock" and world.obs_size == plain.obs_size + 1
    for _ in range(3):
        actions = np.full(world.positions.shape, 0.5)
        world.step(actions)
        plain.step(actions)
    obs = world.observe()
    np.testing.assert_array_equal(obs[..., :-1], plain.observe())  # the other blocks are untouched
    np.testing.assert_allclose(obs[:, 0, -1], world.t)
    assert not world.alive[:, 3].any() and (obs[:, 3] == 0).all()  # zero for the failed agent


# ---------------------------------------------------------------------------- the ellipse
def test_an_ellipse_with_equal_axes_is_the_circle():
    field = paper_field(2, 2, paper_translation(0.1, 2))
    rng = np.random.default_rng(0)
    pts = rng.uniform(-3, 3, (2, 50, 2))
    pts = pts[:, np.linalg.norm(pts[0], axis=-1) > 0.2]
    t = np.array([0.7, 3.1])
    a, b = EllipseTarget(semi_major=2.0, semi_minor=2.0).evaluate(field, pts, t), CircleTarget(2.0).evaluate(field, pts, t)
    for key in ("level", "level_grad", "nearest", "distance", "tangent"):
        np.testing.assert_allclose(getattr(a, key), getattr(b, key), atol=1e-9, err_msg=key)


def test_ellipse_level_gradient_matches_finite_differences():
    field = paper_field(2, 1)
    target = EllipseTarget()
    rng = np.random.default_rng(1)
    pts = rng.uniform(-3, 3, (1, 60, 2))
    # near the centre the nearest-point map jumps between the two ends of the major axis
    pts = pts[:, np.linalg.norm(pts[0] / [2.2, 1.5], axis=-1) > 0.5]
    t = np.array([0.0])
    grad = target.evaluate(field, pts, t).level_grad
    eps, fd = 1e-6, []
    for d in range(2):
        step = np.zeros(2)
        step[d] = eps
        fd.append((target.evaluate(field, pts + step, t).level - target.evaluate(field, pts - step, t).level) / (2 * eps))
    np.testing.assert_allclose(grad, np.stack(fd, axis=-1), atol=1e-5)
    sample = target.evaluate(field, pts, t)
    on = (sample.nearest[..., 0] / 2.2) ** 2 + (sample.nearest[..., 1] / 1.5) ** 2
    np.testing.assert_allclose(on, 1.0, atol=1e-12)  # the nearest point is on the ellipse


def test_the_ellipse_nearest_point_is_the_nearest_one():
    # against the ellipse sampled every 2 pi / 40000 (x = 2.2 cos s, y = 1.5 sin s, the scenario's
    # semi-axes), from points everywhere, inside the evolute (|x| < 1.18, |y| < 1.73) and on the axes too
    rng = np.random.default_rng(3)
    pts = np.concatenate([rng.uniform(-4, 4, (150, 2)), rng.uniform([-1.2, -1.7], [1.2, 1.7], (150, 2)),
                          [[0.0, 0.0], [0.5, 0.0], [-1.0, 0.0], [2.0, 0.0], [0.0, 0.7], [0.0, -3.0]]])
    s = np.linspace(0.0, 2 * np.pi, 40_000, endpoint=False)
    curve = np.stack([2.2 * np.cos(s), 1.5 * np.sin(s)], axis=-1)
    brute = np.linalg.norm(pts[:, None] - curve[None], axis=-1).min(axis=1)
    sample = EllipseTarget().evaluate(paper_field(2, 1), pts[None], np.array([0.0]))
    # never farther than a sampled point, and nearer by at most half a sample spacing (1.5e-4)
    assert np.all(sample.distance[0] <= brute + 1e-12) and np.all(brute - sample.distance[0] < 1.5e-4)
    np.testing.assert_allclose(np.linalg.norm(sample.nearest[0] - pts, axis=-1), sample.distance[0], atol=1e-12)
    np.testing.assert_allclose((sample.nearest[0] / [2.2, 1.5]) ** 2 @ [1.0, 1.0], 1.0, atol=1e-12)
    # the agents of the scenario's start (a ring of radius 0.4 inside the ellipse) see a bounded grad C0
    world = World(make_config("ellipse_2d", start_jitter=0.2), num_envs=8)
    world.reset(seed=1)
    assert np.abs(world.sensing.sample.level_grad).max() < 10


@pytest.mark.parametrize("jitter,seed", [(0.0, 0), (0.05, 2)])
def test_the_snake_reaches_the_ellipse(jitter, seed):
    env = swarm_env.parallel_env("ellipse_2d", start_jitter=jitter)
    snake = make_policy("snake", env)
    obs, _ = env.reset(seed=seed)
    error = env.world.sensing.relative_error[0]
    assert np.median(error) > 0.5  # the start is far off
    while env.agents:
        obs, *_ = env.step(snake({a: obs[a] for a in env.agents}))
    error = env.world.sensing.relative_error[0]
    # most agents reach it; on the exact nearest point's C0 some stall inside, 5-14% off on these
    # starts (docs/guides/adding.md), but none is left near its start
    assert np.median(error) < 3e-3 and (error > 0.05).sum() <= 9 and error.max() < 0.2
    m = env.metrics()
    assert m["alive"] == 25 and m["collisions"] == 0


def test_the_ellipse_draws():
    env = swarm_env.parallel_env("ellipse_2d", render_mode="rgb_array", max_cycles=2)
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0


# ---------------------------------------------------------------------------- the README
def test_readme_listing_is_the_ellipse_file():
    section = _readme_section("Adding a scenario")
    listing = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    assert listing == (ROOT / "swarm_env" / "scenarios" / "ellipse.py").read_text()


def test_readme_walk_through_runs(capsys):
    section = _readme_section("Adding a scenario")
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    exec(compile(blocks[-1], "README: Adding a scenario", "exec"), {})
    out = capsys.readouterr().out
    metrics = eval(out.splitlines()[0], {"np": np, "float64": np.float64})
    assert metrics["mean_relative_error"] < 0.05 and metrics["max_relative_error"] < 0.2
    assert "target: ellipse(" in out and "semi_major=2.2, semi_minor=1.8" in out and "noise_c=0.01" in out
