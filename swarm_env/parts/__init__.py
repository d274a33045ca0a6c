"""The parts a scenario is composed of (:mod:`swarm_env.parts.base` says what a part is)."""

from swarm_env.parts.agents import Agents
from swarm_env.parts.base import FAMILIES, KINDS, Need, Part, param
from swarm_env.parts.faults import Faults
from swarm_env.parts.field import BumpFieldPart, FieldPart, PaperField, RandomField
from swarm_env.parts.observation import FullObservation, ObservationSet, PaperObservation
from swarm_env.parts.reward import Reward
from swarm_env.parts.sensed import SensedRing
from swarm_env.parts.sensing import Proximity
from swarm_env.parts.start import CurveStart, PointsStart, RandomRingStart, RingStart, SphereGridStart, StartPart
from swarm_env.parts.topology import GridLinks, NoLinks, RingLinks, TopologyPart
from swarm_env.targets import CircleTarget, CurveTarget, LevelSetTarget, SphereTarget, TargetPart  # noqa: E402

__all__ = [
    "FAMILIES", "KINDS", "Agents", "BumpFieldPart", "CircleTarget", "CurveStart", "CurveTarget", "Faults", "FieldPart", "FullObservation", "GridLinks",
    "LevelSetTarget", "Need", "NoLinks", "ObservationSet", "PaperField", "PaperObservation", "Part", "PointsStart", "Proximity", "RandomField", "RandomRingStart",
    "Reward", "RingLinks", "RingStart", "SensedRing", "SphereGridStart", "SphereTarget", "StartPart", "TargetPart", "TopologyPart",
    "param",
]
