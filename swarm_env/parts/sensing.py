"""Proximity sensing: the ``k`` nearest agents within the sensing radius (eq. (4)'s sparsing reads
them, and the collision term needs the nearest)."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class Proximity(Part):
    """The ``proximity_k`` nearest living agents within ``sensing_radius`` (``inf``: unlimited),
    nearest first, observed as ``proximity_rel`` (``k * dim``) and ``proximity_mask`` (``k``)."""

    family: ClassVar[str] = "sensing"

    proximity_k: int = param(4, "int>=0")
    sensing_radius: float = param(0.5, "unbounded")

    def validate(self, scenario: Any) -> None:
        pass

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        k = self.proximity_k
        return [("proximity_rel", k * scenario.agents.dim), ("proximity_mask", k)] if k else []
