"""Named scenarios: the paper's experiments, and a random-field task for training.

Each preset is a function returning a :class:`~swarm_env.config.WorldConfig`; its docstring
cites its place in the paper. ``make_config(name, **overrides)`` builds one with any field
overridden (an unknown scenario or keyword is an error listing the valid ones).

| scenario | paper | agents | law it pairs with |
| --- | --- | --- | --- |
| ``paper_2d_single`` | Sec. II, eq. (1), Figs. 1-2 | 1 | gradient-tangent |
| ``paper_2d_sparsing`` | Sec. II, eq. (4), Fig. 4 | 4 | gradient-tangent + sparsing |
| ``paper_2d_expanding`` | Sec. II, Fig. 3 | 3 | gradient-tangent |
| ``paper_2d_swarm`` | Sec. IV, eq. (eqdisc2), Figs. 5-7 | 25 | snake |
| ``paper_2d_time_varying`` | Sec. IV, Figs. 8-9 | 25 | snake |
| ``paper_3d_surface`` | Sec. V, eq. (ELtemp) | 5 x 25 grid | surface snake |
| ``paper_3d_curve`` | Sec. V, eq. (exquisite), Figs. 10-11 | 14 | snake (3D ring) |
| ``paper_3d_time_varying`` | Sec. V, eq. (initsp), Fig. 12 | 5 x 25 grid | surface snake |
| ``paper_2d_swarm_noisy`` | Sec. IV with sensor noise | 25 | snake |
| ``paper_2d_swarm_failures`` | Sec. IV, 5 agents fail at t = 3 | 25 | snake |
| ``paper_2d_swarm_lossy`` | Sec. IV, 30% message loss | 25 | snake |
| ``paper_2d_swarm_lag`` | Sec. IV, actuator lag 0.05 | 25 | snake |
| ``random_field_2d`` | not in the paper | 25 | any |
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from swarm_env.config import CONFIG_FIELDS, WorldConfig, is_int

_SCENARIOS: dict[str, Callable[[], WorldConfig]] = {}


def _scenario(fn: Callable[[], WorldConfig]) -> Callable[[], WorldConfig]:
    _SCENARIOS[fn.__name__] = fn
    return fn


def _near_start(count: int) -> tuple[tuple[float, float], ...]:
    """``count`` starts 0.05 apart around the paper's single-agent start (0.3, 0.5)."""
    offsets = [(0.0, 0.0), (0.05, 0.0), (0.0, 0.05), (0.05, 0.05)]
    return tuple((0.3 + dx, 0.5 + dy) for dx, dy in offsets[:count])


@_scenario
def paper_2d_single() -> WorldConfig:
    """One agent from (0.3, 0.5) finds and follows the radius-2 circle (Sec. II, eq. (1), Figs. 1-2)."""
    return WorldConfig(
        name="paper_2d_single", n_agents=1, start="points", start_points=((0.3, 0.5),), topology="none"
    )


@_scenario
def paper_2d_sparsing() -> WorldConfig:
    """Four agents started close together, with and without sparsing (Sec. II, eq. (4), Fig. 4).

    The paper starts them "with the same initial conditions"; identical starts make the repulsion
    of eq. (4) undefined, so here they start on a square of side 0.05 around (0.3, 0.5).
    """
    return WorldConfig(
        name="paper_2d_sparsing", n_agents=4, start="points", start_points=_near_start(4), topology="none"
    )


@_scenario
def paper_2d_expanding() -> WorldConfig:
    """Three nearby agents follow a circle expanding at v0 = 2 from R0 = 2 (Sec. II, Fig. 3).

    The paper shows t = 0.2 to 3.0, so the episode is 300 steps and the domain is radius 12.
    """
    return WorldConfig(
        name="paper_2d_expanding",
        n_agents=3,
        start="points",
        start_points=_near_start(3),
        topology="none",
        v0=2.0,
        max_cycles=300,
        domain_radius=12.0,
    )


@_scenario
def paper_2d_swarm() -> WorldConfig:
    """25 agents on the radius-0.4 ring around the centre find and circle the radius-2 circle
    (Sec. IV, eq. (eqdisc2), Figs. 5-7). Agent 0 starts at angle 3 pi/4, the agent of Fig. 7."""
    return WorldConfig(name="paper_2d_swarm")


@_scenario
def paper_2d_time_varying() -> WorldConfig:
    """The 25-agent swarm on the field translated by (A0 cos(2 pi t/40), A0 sin(2 pi t/30)),
    A0 = 0.1 (Sec. IV, Figs. 8-9; the paper also reports A0 = 0.15). The circle moves with the
    field."""
    return WorldConfig(name="paper_2d_time_varying", A0=0.1)


def _surface(name: str, a0: float) -> WorldConfig:
    return WorldConfig(
        name=name,
        dim=3,
        n_agents=125,
        target="sphere",
        target_radius=1.0,
        start="sphere_grid",
        start_radius=0.8,
        topology="grid",
        grid_shape=(5, 25),
        domain_radius=3.0,
        A0=a0,
        named_agent=2 * 25 + 4,
        sensing_radius=0.3,
    )


@_scenario
def paper_3d_surface() -> WorldConfig:
    """A deformable surface of agents inside the unit sphere expands onto it (Sec. V, eq. (ELtemp)).

    The paper does not give the grid; here it is the periodic 5 x 25 grid
    ``0.8 (cos a cos b, cos a sin b, sin a)``, ``a = 2 pi s/5``, ``b = 2 pi r/25``: the one grid
    on which the agent the paper names for Fig. 12 (``a = 4 pi/5``, ``b = 8 pi/25``) is a
    grid point (agent ``s * 25 + r`` = 54).
    """
    return _surface("paper_3d_surface", 0.0)


@_scenario
def paper_3d_curve() -> WorldConfig:
    """14 agents start inside the unit sphere on the scaled curve of eq. (exquisite), reach the
    sphere and travel along the curve (Sec. V, Figs. 10-11). Relative error is the distance to
    the curve over the sphere's radius."""
    return WorldConfig(
        name="paper_3d_curve",
        dim=3,
        n_agents=14,
        target="curve",
        target_radius=1.0,
        start="curve",
        start_radius=0.8,
        topology="ring",
        domain_radius=3.0,
        sensing_radius=0.3,
    )


@_scenario
def paper_3d_time_varying() -> WorldConfig:
    """The surface swarm on the 3D field translated by eq. (initsp), A0 = 0.1 (Sec. V, Fig. 12).

    The paper reports the relative error of the agent starting at
    ``0.8 (cos(4 pi/5) cos(8 pi/25), cos(4 pi/5) sin(8 pi/25), sin(4 pi/5))``, a point of the
    5 x 25 surface grid (agent 54), so this scenario is the surface of ``paper_3d_surface`` on the
    moving field; ``paper_3d_curve`` with ``A0=0.1`` is the curve on it.
    """
    return _surface("paper_3d_time_varying", 0.1)


@_scenario
def paper_2d_swarm_noisy() -> WorldConfig:
    """The 25-agent swarm with noisy sensors: std 0.01 on C and 0.05 on each component of grad C
    (not in the paper; see swarm_env.faults)."""
    return dataclasses.replace(paper_2d_swarm(), name="paper_2d_swarm_noisy", noise_c=0.01, noise_grad=0.05)


@_scenario
def paper_2d_swarm_failures() -> WorldConfig:
    """The 25-agent swarm losing 5 neighbouring agents (10 to 14) at t = 3, once it circles the
    boundary; the ring closes around the gap (not in the paper; see swarm_env.faults)."""
    return dataclasses.replace(
        paper_2d_swarm(), name="paper_2d_swarm_failures", failure_schedule=tuple((3.0, i) for i in range(10, 15))
    )


@_scenario
def paper_2d_swarm_lossy() -> WorldConfig:
    """The 25-agent swarm with 30% of link messages lost each step; observations keep the last
    message and its age (the asynchronous setting of Bertozzi, Kemp and Marthaler; not in this
    paper)."""
    return dataclasses.replace(paper_2d_swarm(), name="paper_2d_swarm_lossy", message_loss=0.3)


@_scenario
def paper_2d_swarm_lag() -> WorldConfig:
    """The 25-agent swarm with a first-order actuator lag of time constant 0.05 (not in the paper)."""
    return dataclasses.replace(paper_2d_swarm(), name="paper_2d_swarm_lag", actuation_lag=0.05)


@_scenario
def random_field_2d() -> WorldConfig:
    """Not in the paper: random Gaussian bumps drawn at every reset, target the level set C = 0,
    25 agents on a randomly rotated ring around the highest bump. For training policies that
    must generalise beyond the paper's one field."""
    return WorldConfig(
        name="random_field_2d",
        field_kind="random",
        target="level_set",
        c0=0.0,
        start="random_ring",
        start_radius=0.3,
        start_angle=0.0,
        domain_radius=5.0,
    )


def list_scenarios() -> list[str]:
    """The names of every scenario."""
    return list(_SCENARIOS)


def describe(name: str) -> str:
    """The first paragraph of a scenario's docstring, on one line."""
    return " ".join((_lookup(name).__doc__ or "").strip().split("\n\n")[0].split())


def _lookup(name: str) -> Callable[[], WorldConfig]:
    if name not in _SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; valid scenarios: {', '.join(_SCENARIOS)}")
    return _SCENARIOS[name]


def make_config(scenario: str | WorldConfig = "paper_2d_swarm", **overrides) -> WorldConfig:
    """The config of ``scenario`` with ``overrides`` applied and validated.

    ``scenario`` may also be a ready :class:`WorldConfig`. Changing ``n_agents`` of a grid
    scenario needs a matching ``grid_shape``.
    """
    config = dataclasses.replace(scenario) if isinstance(scenario, WorldConfig) else _lookup(scenario)()
    unknown = sorted(set(overrides) - set(CONFIG_FIELDS))
    if unknown:
        raise TypeError(
            f"unknown keyword(s) {', '.join(map(repr, unknown))} for scenario {config.name!r}; "
            f"valid keywords: {', '.join(CONFIG_FIELDS)}"
        )
    if "n_agents" in overrides and config.start == "points" and "start_points" not in overrides:
        n = overrides["n_agents"]
        # only a valid count trims the points; anything else is named by validate() below
        if is_int(n) and 1 <= n <= len(config.start_points):
            overrides["start_points"] = config.start_points[:n]
    config = dataclasses.replace(config, **overrides)
    config.validate()
    return config
