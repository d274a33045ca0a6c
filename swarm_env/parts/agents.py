"""The swarm itself: how many agents, in which dimension, their time step and speed limit."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.checks import got, is_int
from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class Agents(Part):
    """The vehicles (defaults: the paper's 2D swarm of Section IV).

    | parameter | meaning |
    | --- | --- |
    | ``n_agents``, ``dim`` | swarm size; 2 or 3 |
    | ``dt``, ``max_cycles`` | forward-Euler time step; steps before truncation |
    | ``v_max`` | the norm of a velocity command is clipped to it |
    | ``domain_radius`` | an agent farther than this from the origin is terminated (``inf``: never) |
    | ``named_agent`` | the agent the paper reports on (index) |
    """

    family: ClassVar[str] = "agents"

    n_agents: int = param(25, "int>=1")
    dim: int = param(2)
    dt: float = param(0.01, "positive")
    max_cycles: int = param(1000, "int>=1")
    v_max: float = param(50.0, "positive")
    domain_radius: float = param(4.0, "unbounded")
    named_agent: int = param(0)

    def check_fields(self) -> None:
        if not (is_int(self.dim) and 2 <= self.dim <= 3):
            raise ValueError(f"dim must be 2 or 3, got {got(self.dim)}")
        super().check_fields()
        if not (is_int(self.named_agent) and 0 <= self.named_agent < self.n_agents):
            raise ValueError(
                f"named_agent must be an int indexing an agent (0..{self.n_agents - 1}), got {got(self.named_agent)}"
            )

    def validate(self, scenario: Any) -> None:
        pass
