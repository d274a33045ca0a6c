"""The faults of :mod:`swarm_env.faults` as one part: which are on, and how strong. All off by
default; the table of what each does is in :mod:`swarm_env.faults`."""

from __future__ import annotations

import dataclasses
from typing import Any, ClassVar

from swarm_env.checks import got, is_int, is_real
from swarm_env.parts.base import Part, param


@dataclasses.dataclass(frozen=True)
class Faults(Part):
    """``noise_c``, ``noise_grad`` (sensor noise stds), ``failure_schedule`` (``((time, agent),
    ...)``), ``failure_rate``, ``message_loss`` (a probability per link and step; adds the
    ``link_age`` block where there are links) and ``actuation_lag`` (time constant ``tau``)."""

    family: ClassVar[str] = "faults"

    noise_c: float = param(0.0, "non-negative")
    noise_grad: float = param(0.0, "non-negative")
    failure_schedule: tuple[tuple[float, int], ...] = param(())
    failure_rate: float = param(0.0, "non-negative")
    message_loss: float = param(0.0, "non-negative")
    actuation_lag: float = param(0.0, "non-negative")

    @property
    def lossy(self) -> bool:
        return self.message_loss > 0

    def validate(self, scenario: Any) -> None:
        if not 0.0 <= self.message_loss < 1.0:
            raise ValueError(f"message_loss must be a probability in [0, 1), got {self.message_loss!r}")
        self._validate_failure_schedule(scenario.agents.n_agents)

    def _validate_failure_schedule(self, n: int) -> None:
        """``(time, agent)`` pairs, time finite and > 0, agent an index."""
        schedule = self.failure_schedule
        if not isinstance(schedule, (tuple, list)):
            raise ValueError(f"failure_schedule must be a tuple of (time, agent) pairs, got {got(schedule)}")
        for k, entry in enumerate(schedule):
            if not (isinstance(entry, (tuple, list)) and len(entry) == 2):
                raise ValueError(f"failure_schedule entry {k} must be a (time, agent) pair, got {entry!r}")
            time, agent = entry
            # time 0 would never fire: an agent fails in the first step that reaches its time
            if not (is_real(time) and time == time and abs(time) != float("inf") and time > 0):
                raise ValueError(
                    f"failure_schedule entry {k}: the time must be a finite number > 0 (the first step "
                    f"ends at t = dt), got {got(time)}"
                )
            if not (is_int(agent) and 0 <= agent < n):
                raise ValueError(
                    f"failure_schedule entry {k}: the agent must be an int index 0..{n - 1}, got {got(agent)}"
                )

    def obs_blocks(self, scenario: Any) -> list[tuple[str, int]]:
        links = scenario.topology.n_links
        return [("link_age", links)] if self.lossy and links else []
