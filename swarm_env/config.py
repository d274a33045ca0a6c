"""The configuration of a world is a :class:`~swarm_env.scenario.Scenario` composed of parts
(:mod:`swarm_env.parts`); ``WorldConfig`` is its older name. The checks every part shares live in
:mod:`swarm_env.checks` and are re-exported here."""

from __future__ import annotations

from swarm_env.checks import check_seed, first_bad_point, got, is_int, is_real
from swarm_env.scenario import Scenario, flat_keywords

WorldConfig = Scenario

__all__ = ["Scenario", "WorldConfig", "check_seed", "first_bad_point", "flat_keywords", "got", "is_int", "is_real"]
