"""Past the paper (its Section VI's next step): a concentration carried by the double gyre, whose
boundary stretches and folds over each period of 10."""

from __future__ import annotations

from swarm_env.parts import Agents, LevelSetTarget
from swarm_env.parts.carried import BlobStart, CarriedField
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario


def _gyre(name: str, field: CarriedField) -> Scenario:
    # relative error over the blob's radius: the paper's scale of 2 would make a boundary of
    # radius 0.25 look ten times easier than it is
    return Scenario(
        name=name,
        agents=Agents(max_cycles=1000, domain_radius=3.0, v_max=5.0),
        field=field,
        # two Newton steps (the default is 3): on the gradient law's runs the distance agrees with a
        # converged projection to 3e-10 of the radius (median); the third step bought no accuracy
        # where it matters and cost a third of the step (benchmarks/README.md, the flow row)
        target=LevelSetTarget(c0=0.0, level_scale=0.25, newton_steps=2, max_step=0.1,
                              metric_box=(0.0, 2.0, 0.0, 1.0), metric_grid=160),
        start=BlobStart(),
    )


@register_scenario
def gyre_2d() -> Scenario:
    """Not in the paper: a blob of radius 0.25 released at (0.7, 0.5) into the double gyre (A =
    0.1, eps = 0.25, period 10), target its edge C = 0, for one period; 25 agents start inside it."""
    return _gyre("gyre_2d", CarriedField())


@register_scenario
def random_gyre_2d() -> Scenario:
    """Not in the paper: one random blob per reset released into the double gyre (for training)."""
    return _gyre("random_gyre_2d", CarriedField(random_blobs=1))
