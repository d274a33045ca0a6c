"""Information sets: which of the other parts' observation blocks the agents are given.

| ``observe`` | blocks | what it stands for |
| --- | --- | --- |
| ``full`` (default) | every block the parts add | the environment's richest set, today's observation |
| ``paper`` | every block but ``grad_C0`` | what the paper's agents know: ``C``, ``grad C``, ``C0``, their links, their nearby agents and, on a curve target, the prescribed curve |

The paper writes the goal as ``P = f(C)`` and its agents sense ``C``, its gradient and the target
level ``C0`` where they are, and hear their neighbours (Sections I-II). ``grad_C0`` is ``C0``'s
dependence on the agent's absolute position (on a fixed field it encodes the target's geometry;
PAPER_NOTES item 10), so the ``paper`` set withholds it. The curve blocks (``curve_offset``,
``curve_tangent``) stay: on the 3D curve the paper gives its agents the prescribed curve (Sec. V
evaluates ``C0`` "at x, y and z given by (exquisite)", Sec. I says "each agent has the position of
the boundary"), and ``C``, ``grad C`` and ``C0`` alone cannot single the curve out (PAPER_NOTES
item 14). Before swarm_env 0.2.0 (``paper_3d_curve-v0``) the ``paper`` set withheld them too.
The scripted laws read the layout and run on both sets (:mod:`baselines.policies`);
``swarm-env benchmark --suite paper`` reports every claim under both.
"""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.parts.base import Part


@dataclasses.dataclass(frozen=True)
class ObservationSet(Part):
    """The base of information sets: the names of the blocks it withholds (``withheld``)."""

    family: ClassVar[str] = "observation"
    selector: ClassVar[str | None] = "observe"
    #: Blocks of the other parts this set leaves out of the observation.
    withheld: ClassVar[tuple[str, ...]] = ()

    def validate(self, scenario: Any) -> None:
        pass

    def keeps(self, block: str) -> bool:
        """Whether the observation holds the block ``block``."""
        return block not in self.withheld


@dataclasses.dataclass(frozen=True)
class FullObservation(ObservationSet):
    """Every block the scenario's parts add."""

    kind: ClassVar[str] = "full"


@dataclasses.dataclass(frozen=True)
class PaperObservation(ObservationSet):
    """What the paper's agents know (module table): no ``grad_C0``."""

    kind: ClassVar[str] = "paper"
    # Departs from paper_3d_curve-v0, which withheld the curve blocks too (swarm_env.versions).
    withheld: ClassVar[tuple[str, ...]] = ("grad_C0",)
