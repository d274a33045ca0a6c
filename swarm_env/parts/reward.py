"""The reward's weights and shaping (the terms themselves: :mod:`swarm_env.rewards`)."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class Reward(Part):
    """``w_error * error + w_progress * progress + w_collision * collision`` (see
    :mod:`swarm_env.rewards`); ``min_distance`` is the collision distance, ``progress_speed`` and
    ``progress_band`` shape the progress term.

    Two optional shapings, off by default (the terms are then exactly the paper-style ones):
    ``error_scale > 0`` makes the error term ``-error_scale log(1 + relative_error / error_scale)``:
    equal to the linear term near the boundary, it grows only logarithmically beyond
    ``error_scale``, so a large ``w_error`` pays for precision near the boundary without letting the
    large errors of the approach swamp the reward; and ``separation_distance
    > min_distance`` ramps the collision term from 0 at that distance to ``-separation_weight`` at
    ``min_distance`` (1 by default, a collision's -1), so that a policy learns to keep clear before
    it touches; a ``separation_weight`` below 1 makes the ramp wide and weak beside a strong
    collision (a crowded boundary costs little, touching much). ``alive_bonus`` is added to every living
    agent's reward at every step (Gymnasium's MuJoCo ``healthy_reward``): with a negative error term
    and agents removed when they leave the domain, leaving early is otherwise the cheapest way to
    end the penalties, which a learner finds first. ``progress_peak`` makes the progress term pay
    most at ``progress_speed`` and less above it (``2 - v_t / progress_speed``), as the snake
    travels at one speed: agents that travel at one speed keep their spacing."""

    family: ClassVar[str] = "reward"

    w_error: float = param(1.0, "finite")
    w_progress: float = param(0.05, "finite")
    w_collision: float = param(1.0, "finite")
    min_distance: float = param(0.05, "positive")
    progress_speed: float = param(2.0, "positive")
    progress_band: float = param(0.05, "positive")
    error_scale: float = param(0.0, "non-negative")
    separation_distance: float = param(0.0, "non-negative")
    separation_weight: float = param(1.0, "non-negative")
    alive_bonus: float = param(0.0, "finite")
    progress_peak: bool = param(False)

    def validate(self, scenario: Any) -> None:
        radius = scenario.sensing.sensing_radius
        if not self.min_distance <= radius:
            raise ValueError(
                f"min_distance must be positive and at most sensing_radius ({radius}), got {self.min_distance!r}"
            )
        if not isinstance(self.progress_peak, bool):
            raise ValueError(f"progress_peak must be True or False, got {self.progress_peak!r}")
        sep = self.separation_distance
        if sep != 0.0 and not self.min_distance < sep <= radius:
            raise ValueError(
                f"separation_distance must be 0 (off) or above min_distance ({self.min_distance}) and at most "
                f"sensing_radius ({radius}), got {sep!r}"
            )
