"""Training with faults drawn at random per episode: :class:`FaultMixVecEnv`.

``swarm-env train --train-faults clean,noisy,failures,lossy,lag`` trains on ``num_envs`` worlds
of one env each; at every reset of a world (the first, and each end of episode) a fault kind is
drawn uniformly from the list and its intensity scaled by a factor drawn uniformly in
``[0.5, 1.5]``:

| kind | the next episode's faults |
| --- | --- |
| ``clean`` | none (the scenario itself) |
| ``noisy`` | ``noise_c`` and ``noise_grad`` of ``<scenario>_noisy``, times the factor |
| ``failures`` | ``failure_rate = 0.07 x factor`` per agent and second: about 20% of the agents fail in a 3 s training episode, at random times (the evaluation scenario ``<scenario>_failures`` fails 5 fixed agents at t = 3, after the end of a training episode) |
| ``lossy`` | ``message_loss`` of ``<scenario>_lossy``, times the factor (below 0.95) |
| ``lag`` | ``actuation_lag`` of ``<scenario>_lag``, times the factor |

Each world is a :class:`swarm_env.vector.BoundaryVecEnv` of one env; the slots of world ``m``
are ``m * N ... m * N + N - 1`` as in a single vec env of ``num_envs`` worlds, with the same
autoreset contract (the last observation of an episode is its ``terminal_observation``; the
returned one is the first of the next episode, under its new faults). The layouts must agree
(the local frames have no ``link_age`` block, so they do); the world frame with message loss does
not, and is refused.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from agents.mix_env import MixVecEnv
from swarm_env.scenarios import list_scenarios, make_config

FAULT_KINDS = ("clean", "noisy", "failures", "lossy", "lag")
FAILURE_RATE = 0.07
_FIELDS = {"noisy": ("noise_c", "noise_grad"), "lossy": ("message_loss",), "lag": ("actuation_lag",)}


def check_fault_kinds(scenario: str, kinds: Sequence[str]) -> None:
    """``ValueError`` naming what is wrong unless every kind is known and has its scenario."""
    if not kinds:
        raise ValueError(f"train_faults must name at least one of {FAULT_KINDS}")
    for kind in kinds:
        if kind not in FAULT_KINDS:
            raise ValueError(f"unknown fault kind {kind!r} in train_faults; expected some of {FAULT_KINDS}")
        if kind in _FIELDS and f"{scenario}_{kind}" not in list_scenarios():
            raise ValueError(f"fault kind {kind!r} takes its settings from scenario {scenario}_{kind!s}, which does not exist")


def fault_overrides(scenario: str, kind: str, factor: float) -> dict[str, Any]:
    """The ``WorldConfig`` fields of one draw (the module table)."""
    if kind == "clean":
        return {}
    if kind == "failures":
        return {"failure_rate": FAILURE_RATE * factor}
    source = make_config(f"{scenario}_{kind}")
    out = {name: getattr(source, name) * factor for name in _FIELDS[kind]}
    if "message_loss" in out:
        out["message_loss"] = min(out["message_loss"], 0.95)
    return out


class FaultMixVecEnv(MixVecEnv):
    """``num_envs`` one-env worlds of ``scenario`` whose faults are redrawn at every reset (see
    the module docstring); ``env_kwargs`` and ``overrides`` are those of every
    :class:`~swarm_env.vector.BoundaryVecEnv`. ``kinds_now`` is the kind each world runs now."""

    def __init__(self, scenario: str, num_envs: int, kinds: Sequence[str], *, seed: int = 0,
                 env_kwargs: dict[str, Any] | None = None, overrides: dict[str, Any] | None = None) -> None:
        check_fault_kinds(scenario, kinds)
        self.scenario, self.kinds = scenario, tuple(kinds)
        frame = (env_kwargs or {}).get("frame", "world")
        if frame == "world" and any(k == "lossy" for k in self.kinds):
            raise ValueError("message loss adds link_age to the world frame's layout: use a local frame with train_faults")
        n_agents = make_config(scenario, **(overrides or {})).n_agents
        super().__init__([n_agents] * num_envs, seed=seed, env_kwargs=env_kwargs, overrides=overrides)
        self.n_agents = n_agents

    def draw(self, m: int) -> tuple[str, dict[str, Any], str]:
        kind = self.kinds[int(self.rng.integers(len(self.kinds)))]
        factor = float(self.rng.uniform(0.5, 1.5))
        return self.scenario, fault_overrides(self.scenario, kind, factor), kind
