"""A separation shield around any policy: ``swarm-env eval --policies ppo:DIR+shield``.

A learned policy is a function fitted to rewards; nothing in it guarantees that two vehicles never
touch. Robots add a safety layer between the policy and the motors that overrides the command
only when it must (shielding, control barrier functions). :class:`SeparationShield` is the
simplest such layer that acts on what an agent senses: its ``proximity_rel`` slots (the nearest
agents within the sensing radius, relative positions, the world frame).

For every sensed neighbour, with ``u`` the unit vector towards it and ``d`` its distance, the
agent's speed towards it, ``v . u``, may be at most ``(d - keep) / (2 dt)``, where ``keep`` is
``margin`` times the scenario's ``min_distance``:

| neighbour | the rule |
| --- | --- |
| far (``d > keep``) | it may approach, by at most half the free gap ``d - keep`` in the step |
| too close (``d < keep``) | it must move away, by half the missing gap |

A command that breaks the rule loses the excess of ``v . u`` along ``u`` (three sweeps over the
neighbours, since removing an excess towards one may add some towards another); the rest of the
command passes unchanged.

Every agent runs the same rule on its own sensing, so the two agents of a pair close at most
``d - keep`` in a step, and a pair closer than ``keep`` opens to ``keep``: no pair that both agents
sense comes closer than ``keep`` after a step (closing speeds that lateral motion only reduces).
Two cases escape the guarantee: an agent squeezed between neighbours on opposite sides, where no
command meets every constraint and the three sweeps leave some excess, and a pair closer than
``keep`` whose opening command the world's ``v_max`` clip shortens. Agents beyond the sensing radius ``r`` cannot meet in one step while the commands stay below
``(r - keep) / (2 dt)`` (20 on the paper's scenarios; the learned policies command at most 17).
On the paper's circle the 25 agents are 0.5 apart and the shield does not act in steady state. It is not in the
paper (whose sparsing term, eq. (spars), is a soft repulsion within ``R``), and it is not
learned: the tables report each learned policy with and without it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from swarm_env.shield import check_margin, shield_velocities


class SeparationShield:
    """``policy`` (``act_batch(obs) -> (E, N, dim)`` world-frame velocities) with the module's
    rule (:func:`swarm_env.shield.shield_velocities`) applied to its commands; ``layout`` is the
    world's observation layout."""

    def __init__(self, policy: Any, layout: dict[str, slice], dt: float, min_distance: float,
                 margin: float = 2.0) -> None:
        if "proximity_rel" not in layout:
            raise ValueError("the shield reads the proximity blocks, which this layout does not have")
        self.policy, self.layout, self.dt = policy, dict(layout), float(dt)
        self.keep = float(check_margin(margin) * min_distance)

    def reset(self) -> None:
        if hasattr(self.policy, "reset"):
            self.policy.reset()

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return shield_velocities(self.policy.act_batch(obs), obs, self.layout, self.keep, self.dt)


def shielded(policy: Any, world: Any, margin: float = 2.0) -> SeparationShield:
    """``policy`` behind a :class:`SeparationShield` with ``world``'s layout, ``dt`` and
    ``min_distance``, and ``margin``."""
    return SeparationShield(policy, world.layout, world.config.dt, world.config.min_distance, margin)
