"""Tasks for training policies that must generalise beyond the paper's one field."""

from __future__ import annotations

from swarm_env.parts import Agents, LevelSetTarget, RandomField, RandomRingStart
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario


@register_scenario
def random_field_2d() -> Scenario:
    """Not in the paper: random Gaussian bumps drawn at every reset, target the level set C = 0,
    25 agents on a randomly rotated ring around the highest bump. For training policies that
    must generalise beyond the paper's one field."""
    return Scenario(
        name="random_field_2d",
        agents=Agents(domain_radius=5.0),
        field=RandomField(),
        target=LevelSetTarget(c0=0.0),
        start=RandomRingStart(start_radius=0.3),
    )
