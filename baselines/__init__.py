"""Scripted baselines: the paper's laws as decentralised policies, and the figure reproduction.

| name | what |
| --- | --- |
| :mod:`baselines.laws` | each equation of the paper once, on batched arrays |
| :mod:`baselines.policies` | the policies and :func:`make_policy` |
| :mod:`baselines.reproduce` | runs every paper scenario, writes ``results.md`` and the figures |
"""

from __future__ import annotations

from baselines.policies import (
    POLICY_NAMES,
    BatchPolicy,
    GradientTangentPolicy,
    LawConstants,
    ObservationPolicy,
    PolicyPerAgent,
    RandomPolicy,
    SnakePolicy,
    SurfaceSnakePolicy,
    both_ways,
    make_policy,
)

__all__ = [
    "POLICY_NAMES",
    "BatchPolicy",
    "LawConstants",
    "GradientTangentPolicy",
    "ObservationPolicy",
    "PolicyPerAgent",
    "RandomPolicy",
    "SnakePolicy",
    "SurfaceSnakePolicy",
    "both_ways",
    "make_policy",
]
