"""The reward's weights and shaping (the terms themselves: :mod:`swarm_env.rewards`)."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class Reward(Part):
    """``w_error * error + w_progress * progress + w_collision * collision`` (see
    :mod:`swarm_env.rewards`); ``min_distance`` is the collision distance, ``progress_speed`` and
    ``progress_band`` shape the progress term."""

    family: ClassVar[str] = "reward"

    w_error: float = param(1.0, "finite")
    w_progress: float = param(0.05, "finite")
    w_collision: float = param(1.0, "finite")
    min_distance: float = param(0.05, "positive")
    progress_speed: float = param(2.0, "positive")
    progress_band: float = param(0.05, "positive")

    def validate(self, scenario: Any) -> None:
        radius = scenario.sensing.sensing_radius
        if not self.min_distance <= radius:
            raise ValueError(
                f"min_distance must be positive and at most sensing_radius ({radius}), got {self.min_distance!r}"
            )
