"""Every composition of parts either runs or is refused by validation (issue 23).

The space is read from the registries (:func:`swarm_env.list_scenarios`,
:data:`swarm_env.scenario.SELECTORS`, :data:`swarm_env.parts.KINDS`), so a new scenario or a new
kind of any part is covered with no edit here. The contract of a composition: ``make_config``
either raises ``ValueError`` or ``TypeError`` (no world built), or a world of it resets and steps
with finite observations, rewards and metrics (the metrics' documented sentinels aside).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import swarm_env
from swarm_env.compat import accepted_kinds
from swarm_env.fields import paper_field
from swarm_env.parts import FAMILIES, KINDS
from swarm_env.scenario import SELECTORS, SLOTS, flat_keywords
from swarm_env.targets import CircleTarget
from swarm_env.world import World

# a numpy warning (overflow, invalid value) is a failure: no numpy error may escape a composition
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

SCENARIOS = swarm_env.list_scenarios()
SWAPS = [(selector, kind) for selector, slot in SELECTORS.items() for kind in KINDS[slot]]
STEPS = 5


def run(config: swarm_env.Scenario, num_envs: int = 2, seed: int = 0) -> None:
    """Reset and step a world of ``config``; assert what it hands out is finite."""
    world = World(config, num_envs=num_envs)
    world.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(STEPS):
        result = world.step(rng.normal(0.0, 1.0, (num_envs, config.n_agents, config.dim)))
        obs = world.observe()
        assert np.isfinite(obs).all(), {k: int((~np.isfinite(obs[..., s])).sum()) for k, s in world.layout.items()}
        assert np.isfinite(result.rewards).all()
    check_metrics(world.metrics())


def check_metrics(metrics: dict[str, np.ndarray]) -> None:
    """Finite, but for the sentinels :meth:`World.swarm_metrics` and :mod:`swarm_env.components`
    document: NaN errors with no agent alive, an infinite pair distance with fewer than two, NaN
    padding of the per-component figures."""
    alive = np.asarray(metrics["alive"])
    for key, value in metrics.items():
        value = np.asarray(value, dtype=float)
        if key in ("mean_relative_error", "max_relative_error"):
            value = value[alive > 0]
        elif key == "min_pair_distance":
            value = value[alive > 1]
        elif key.startswith("component_"):
            assert not np.isinf(value).any(), key
            continue
        assert np.isfinite(value).all(), (key, value)


@functools.cache
def table(name: str) -> dict[str, dict[str, str | None]]:
    return accepted_kinds(name)


# ---------------------------------------------------------------------------- every single swap
@pytest.mark.parametrize("selector,kind", SWAPS, ids=[f"{s}={k}" for s, k in SWAPS])
@pytest.mark.parametrize("name", SCENARIOS)
def test_single_swap_runs_or_is_refused_by_validation(name, selector, kind):
    refusal = table(name)[selector][kind]
    try:
        config = swarm_env.make_config(name, **{selector: kind})
    except (ValueError, TypeError) as exc:
        assert refusal == str(exc), "accepted_kinds disagrees with make_config"
        assert kind in str(exc), f"the refusal does not name the kind {kind!r}: {exc}"
        return
    assert refusal is None, "accepted_kinds refuses a swap that make_config accepts"
    run(config)


def _unmet_needs(name: str):
    """(scenario, selector, kind, part, need, other) for every single swap with an unmet need."""
    out = []
    for selector, kind in SWAPS:
        try:
            swapped = swarm_env.make_config(name).replace(**{selector: kind})
        except (ValueError, TypeError):
            continue
        for slot in SLOTS:
            part = getattr(swapped, slot)
            for need in part.active_needs():
                other = getattr(swapped, need.slot)
                if need.capability not in other.provides:
                    out.append((selector, kind, part, need, other))
    return out


@pytest.mark.parametrize("name", SCENARIOS)
def test_an_unmet_need_names_both_parts_and_an_accepted_fix(name):
    for selector, kind, part, _need, other in _unmet_needs(name):
        with pytest.raises(ValueError) as info:
            swarm_env.make_config(name, **{selector: kind})
        message = str(info.value)
        if message != table(name)[selector][kind] or "needs" not in message:
            continue  # another rule refused it first
        assert f"{part.selector} {part.kind!r}" in message, message
        assert f"{other.selector} {other.kind!r}" in message, message
        fixes = message.split(": use ", 1)[1]
        # every swap the message proposes is accepted
        for fix in fixes.split("; or "):
            key, kinds = fix.split("=", 1)
            for proposed in kinds.split(" or "):
                value = {"False": False}.get(proposed, proposed.strip("'"))
                swarm_env.make_config(swarm_env.make_config(name).replace(**{selector: kind}), **{key: value})


def test_the_needs_are_declared_and_met_somewhere():
    """Every declared need names a real slot, and some registered kind of it provides it."""
    declared = 0
    for slot in SLOTS:
        for cls in [FAMILIES[slot], *KINDS[slot].values()]:
            for need in cls.needs:
                declared += 1
                assert need.slot in SLOTS and need.slot != slot
                assert any(need.capability in other.provides for other in KINDS[need.slot].values()), need
                assert need.when is None or need.when in cls.params()
    assert declared >= 3  # random_ring, blob and observe_difference


# ---------------------------------------------------------------------------- the pairings made to work
def test_a_circle_on_a_field_without_bumps_is_the_bump_kernel_in_numpy():
    """The numpy circle of a non-bump field (the carried puffs) against the compiled one, on the
    paper's field seen through a plain object with only ``evaluate`` and ``frame_offset``."""

    @dataclasses.dataclass
    class Plain:
        inner: object

        def evaluate(self, points, t):
            return self.inner.evaluate(points, t)

        def frame_offset(self, t):
            return self.inner.frame_offset(t)

    bumps = paper_field(2, 3)
    rng = np.random.default_rng(3)
    points = rng.normal(0.0, 1.5, (3, 7, 2))
    points[0, 0] = 0.0  # the centre: the projection's fallback
    t = np.zeros(3)
    target = CircleTarget(target_radius=1.7)
    compiled, plain = target.evaluate(bumps, points, t), target.evaluate(Plain(bumps), points, t)
    for key in ("level", "level_grad", "nearest", "distance", "tangent"):
        np.testing.assert_allclose(getattr(plain, key), getattr(compiled, key), rtol=1e-12, atol=1e-14, err_msg=key)


@pytest.mark.parametrize("name", ["gyre_2d", "random_gyre_2d"])
def test_random_ring_on_a_carried_field_rings_the_blob(name):
    config = swarm_env.make_config(name, start="random_ring")
    world = World(config, num_envs=3)
    world.reset(seed=5)
    centre = world.positions.mean(axis=1)
    np.testing.assert_allclose(centre, world.field.blob_centres, atol=1e-12)
    radius = np.linalg.norm(world.positions - centre[:, None], axis=-1)
    np.testing.assert_allclose(radius, config.start_radius)


def test_a_circle_on_a_carried_field_stays_in_its_fixed_frame():
    config = swarm_env.make_config("gyre_2d", target="circle", target_radius=0.3, centre=(0.7, 0.5))
    world = World(config, num_envs=1)
    world.reset(seed=0)
    for _ in range(3):
        world.step(np.zeros((1, config.n_agents, 2)))
    np.testing.assert_allclose(config.target.centre_at(world.field, world.t), [[0.7, 0.5]])
    rel = world.sensing.sample.nearest - np.array([0.7, 0.5])
    np.testing.assert_allclose(np.linalg.norm(rel, axis=-1), 0.3)


def test_a_curve_swapped_in_for_a_sphere_is_centred_at_the_origin():
    swapped = swarm_env.make_config("paper_3d_surface", target="curve")
    assert swapped.centre is None  # carried over from the sphere
    own = swarm_env.make_config("paper_3d_curve")
    points = np.random.default_rng(0).normal(0.0, 1.0, (1, 9, 3))
    field = own.field.build(own, 1)
    a, b = swapped.target.evaluate(field, points, np.zeros(1)), own.target.evaluate(field, points, np.zeros(1))
    np.testing.assert_array_equal(a.nearest, b.nearest)


# ---------------------------------------------------------------------------- random compositions
#: keyword -> its rule (``"positive"``, ``"int>=1"``, ...; None: the part checks it) and default
RULES = {}
for _slot in SLOTS:
    for _cls in [FAMILIES[_slot], *KINDS[_slot].values()]:
        for _f in dataclasses.fields(_cls):
            if _f.init and _f.name not in RULES:
                default = _f.default if _f.default is not dataclasses.MISSING else None
                RULES[_f.name] = (_f.metadata.get("rule"), default)
FLAT = [k for k in flat_keywords() if k in RULES]
#: values no rule accepts for a number
BEYOND = [float("nan"), float("inf"), -float("inf"), "1", True, None, (), -1, 0, -0.5, 2.5, (1, 2, 3)]


def _value(rule, default):
    """A value within ``rule`` on the scale of ``default``, or one beyond any rule."""
    within = {
        "finite": st.floats(-1.0, 1.0) if not default else st.floats(0.25, 4.0).map(lambda x: x * default),
        "positive": st.floats(0.25, 4.0).map(lambda x: x * (default or 1.0)),
        "non-negative": st.floats(0.0, 4.0).map(lambda x: x * (default or 0.1)),
        "unbounded": st.one_of(st.just(float("inf")), st.floats(0.25, 4.0).map(lambda x: x * min(default or 1.0, 10.0))),
        "grid": st.one_of(st.none(), st.tuples(st.integers(1, 6), st.integers(1, 26))),
    }.get(rule)
    if within is None and rule and rule.startswith("int>="):
        low = int(rule[5:])
        within = st.integers(low, max(low + 3, min(default or 0, 30)))
    if within is None:
        within = st.just(default)
    return st.one_of(within, within, st.sampled_from(BEYOND))


@st.composite
def compositions(draw):
    name = draw(st.sampled_from(SCENARIOS))
    overrides = {}
    for selector in draw(st.lists(st.sampled_from(list(SELECTORS)), min_size=2, max_size=4, unique=True)):
        overrides[selector] = draw(st.sampled_from(list(KINDS[SELECTORS[selector]])))
    for key in draw(st.lists(st.sampled_from(FLAT), max_size=3, unique=True)):
        overrides[key] = draw(_value(*RULES[key]))
    return name, overrides


def _state(config: swarm_env.Scenario):
    return config.flat(), config.changes, config.describe()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(compositions())
def test_random_compositions_run_or_are_refused_and_leave_nothing_behind(composition):
    name, overrides = composition
    base = swarm_env.make_config(name)
    before = _state(base)
    registry = {slot: dict(kinds) for slot, kinds in KINDS.items()}
    try:
        config = swarm_env.make_config(base, **dict(overrides))
    except (ValueError, TypeError) as exc:
        assert str(exc)
    else:
        run(config, num_envs=1)
    assert _state(base) == before, "a composition changed the scenario it started from"
    assert {slot: dict(kinds) for slot, kinds in KINDS.items()} == registry
    assert _state(swarm_env.make_config(name)) == before
