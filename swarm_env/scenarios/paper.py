"""The paper's experiments (Sections II, IV and V), each composed of parts."""

from __future__ import annotations

from swarm_env.parts import (
    Agents,
    CurveStart,
    CurveTarget,
    GridLinks,
    NoLinks,
    PaperField,
    PointsStart,
    Proximity,
    SphereGridStart,
    SphereTarget,
)
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario
from swarm_env.targets import CircleTarget


def near_start(count: int) -> tuple[tuple[float, float], ...]:
    """``count`` starts 0.05 apart around the paper's single-agent start (0.3, 0.5)."""
    offsets = [(0.0, 0.0), (0.05, 0.0), (0.0, 0.05), (0.05, 0.05)]
    return tuple((0.3 + dx, 0.5 + dy) for dx, dy in offsets[:count])


@register_scenario
def paper_2d_single() -> Scenario:
    """One agent from (0.3, 0.5) finds and follows the radius-2 circle (Sec. II, eq. (1), Figs. 1-2)."""
    return Scenario(
        name="paper_2d_single", agents=Agents(n_agents=1), start=PointsStart(start_points=((0.3, 0.5),)),
        topology=NoLinks(),
    )


@register_scenario
def paper_2d_sparsing() -> Scenario:
    """Four agents started close together, with and without sparsing (Sec. II, eq. (4), Fig. 4).

    The paper starts them "with the same initial conditions"; identical starts make the repulsion
    of eq. (4) undefined, so here they start on a square of side 0.05 around (0.3, 0.5).
    """
    return Scenario(
        name="paper_2d_sparsing", agents=Agents(n_agents=4), start=PointsStart(start_points=near_start(4)),
        topology=NoLinks(),
    )


@register_scenario
def paper_2d_expanding() -> Scenario:
    """Three nearby agents follow a circle expanding at v0 = 2 from R0 = 2 (Sec. II, Fig. 3).

    The paper shows t = 0.2 to 3.0, so the episode is 300 steps and the domain is radius 12.

    How the case was read: the paper's caption speaks of an evolving concentration surface, but
    gives no law for it; here the field stays the paper's static one and only the target circle
    grows, ``R(t) = 2 + v0 t``. Beyond R of about 5, ``C`` and ``C0`` are equal to float32, so
    the target observes ``C - C0`` in its own float64-computed block (``observe_difference``).
    """
    return Scenario(
        name="paper_2d_expanding",
        agents=Agents(n_agents=3, max_cycles=300, domain_radius=12.0),
        start=PointsStart(start_points=near_start(3)),
        topology=NoLinks(),
        target=CircleTarget(v0=2.0, observe_difference=True),
    )


@register_scenario
def paper_2d_swarm() -> Scenario:
    """25 agents on the radius-0.4 ring around the centre find and circle the radius-2 circle
    (Sec. IV, eq. (eqdisc2), Figs. 5-7). Agent 0 starts at angle 3 pi/4, the agent of Fig. 7."""
    return Scenario(name="paper_2d_swarm")


@register_scenario
def paper_2d_time_varying() -> Scenario:
    """The 25-agent swarm on the field translated by (A0 cos(2 pi t/40), A0 sin(2 pi t/30)),
    A0 = 0.1 (Sec. IV, Figs. 8-9; the paper also reports A0 = 0.15). The circle moves with the
    field."""
    return Scenario(name="paper_2d_time_varying", field=PaperField(A0=0.1))


def _surface(name: str, a0: float) -> Scenario:
    return Scenario(
        name=name,
        agents=Agents(dim=3, n_agents=125, domain_radius=3.0, named_agent=2 * 25 + 4),
        field=PaperField(A0=a0),
        target=SphereTarget(target_radius=1.0),
        start=SphereGridStart(start_radius=0.8, grid_shape=(5, 25)),
        topology=GridLinks(grid_shape=(5, 25)),
        sensing=Proximity(sensing_radius=0.3),
    )


@register_scenario
def paper_3d_surface() -> Scenario:
    """A deformable surface of agents inside the unit sphere expands onto it (Sec. V, eq. (ELtemp)).

    The paper does not give the grid; here it is the periodic 5 x 25 grid
    ``0.8 (cos a cos b, cos a sin b, sin a)``, ``a = 2 pi s/5``, ``b = 2 pi r/25``: the one grid
    on which the agent the paper names for Fig. 12 (``a = 4 pi/5``, ``b = 8 pi/25``) is a
    grid point (agent ``s * 25 + r`` = 54).
    """
    return _surface("paper_3d_surface", 0.0)


@register_scenario
def paper_3d_curve() -> Scenario:
    """14 agents start inside the unit sphere on the scaled curve of eq. (exquisite), reach the
    sphere and travel along the curve (Sec. V, Figs. 10-11). Relative error is the distance to
    the curve over the sphere's radius."""
    return Scenario(
        name="paper_3d_curve",
        agents=Agents(dim=3, n_agents=14, domain_radius=3.0),
        target=CurveTarget(target_radius=1.0),
        start=CurveStart(start_radius=0.8),
        sensing=Proximity(sensing_radius=0.3),
    )


@register_scenario
def paper_3d_time_varying() -> Scenario:
    """The surface swarm on the 3D field translated by eq. (initsp), A0 = 0.1 (Sec. V, Fig. 12).

    The paper reports the relative error of the agent starting at
    ``0.8 (cos(4 pi/5) cos(8 pi/25), cos(4 pi/5) sin(8 pi/25), sin(4 pi/5))``, a point of the
    5 x 25 surface grid (agent 54), so this scenario is the surface of ``paper_3d_surface`` on the
    moving field; ``paper_3d_curve`` with ``A0=0.1`` is the curve on it.
    """
    return _surface("paper_3d_time_varying", 0.1)

