"""The paper's 2D swarm under faults (not in the paper; see :mod:`swarm_env.faults`)."""

from __future__ import annotations

from swarm_env.parts import Faults
from swarm_env.scenario import Scenario
from swarm_env.scenarios import register_scenario


def _swarm(name: str, **faults) -> Scenario:
    return Scenario(name=name, faults=Faults(**faults))


@register_scenario
def paper_2d_swarm_noisy() -> Scenario:
    """The 25-agent swarm with noisy sensors: std 0.01 on C and 0.05 on each component of grad C
    (not in the paper; see swarm_env.faults)."""
    return _swarm("paper_2d_swarm_noisy", noise_c=0.01, noise_grad=0.05)


@register_scenario
def paper_2d_swarm_failures() -> Scenario:
    """The 25-agent swarm losing 5 neighbouring agents (10 to 14) at t = 3, once it circles the
    boundary; the ring closes around the gap (not in the paper; see swarm_env.faults)."""
    return _swarm("paper_2d_swarm_failures", failure_schedule=tuple((3.0, i) for i in range(10, 15)))


@register_scenario
def paper_2d_swarm_lossy() -> Scenario:
    """The 25-agent swarm with 30% of link messages lost each step; observations keep the last
    message and its age (the asynchronous setting of Bertozzi, Kemp and Marthaler; not in this
    paper)."""
    return _swarm("paper_2d_swarm_lossy", message_loss=0.3)


@register_scenario
def paper_2d_swarm_lag() -> Scenario:
    """The 25-agent swarm with a first-order actuator lag of time constant 0.05 (not in the paper)."""
    return _swarm("paper_2d_swarm_lag", actuation_lag=0.05)
