"""What sets each agent's offset from the curve? ``python curve_agents.py SPEC [SPEC ...]`` from a clone.

A diagnostic, not a benchmark, beside ``curve_offset.py`` (same worlds: ``paper_3d_curve`` on 4 envs
reset with seed 5, start jitter 0.05). Over the second half of the episode, each agent's offset
from its nearest point ``p`` on the curve is split into a radial part (along the sphere's normal
``p / |p|``: negative inside the sphere) and a lateral part (on the sphere, beside the curve).
Over the 56 agents (4 envs x 14) this prints:

| column | meaning |
| --- | --- |
| ``mean`` | mean relative error over every agent and step |
| ``radial share`` | mean of ``radial^2 / |offset|^2``: how much of the offset is off the sphere |
| ``inside`` | agents whose mean radial offset is negative (inside the sphere), of 56 |
| ``corr curvature`` | correlation over agents of the mean error with the curve's mean curvature at the agent's nearest points |
| ``per step`` | the correlation of the error with the curvature at the nearest point over every agent-step (each agent laps the curve, so its mean curvature is near the curve's; this one sees where on the curve the error is) |
| ``corr speed`` | the same with the agent's mean speed along the curve |
| ``corr spacing`` | the same with the agent's mean distance to its nearest other agent |
| ``near / alone`` | mean error over the agent-steps with another agent inside the sensing radius (0.3), and over the others |
| ``speed`` | median over agents of the mean speed along the curve (arc length per unit time; a jump of branch at the crossing counts 0) |
| ``worst 3`` | the three largest agents' mean errors, each with its mean radial part and its mean distance to its nearest other agent |
"""

import sys

import numpy as np

from agents.backends import make_any_policy
from swarm_env.episodes import run_episodes
from swarm_env.rewards import living_pairs, pair_distances
from swarm_env.scenarios import make_config
from swarm_env.targets import viviani_curve
from swarm_env.world import World


def curvature(phi: np.ndarray) -> np.ndarray:
    """``|p' x p''| / |p'|^3`` of eq. (exquisite) on the unit sphere."""
    _, d1, d2 = viviani_curve(phi)
    return np.linalg.norm(np.cross(d1, d2), axis=-1) / np.linalg.norm(d1, axis=-1) ** 3


def second_half(spec: str) -> tuple[World, dict[str, np.ndarray]]:
    """Run ``spec`` on the diagnostic's worlds; the world at the end, and each record of the
    second half's states (``steps // 2`` to ``steps - 1``) as ``(T, E * N)``."""
    world = World(make_config("paper_3d_curve", start_jitter=0.05), num_envs=4)
    steps = world.config.max_cycles
    rec: dict[str, list[np.ndarray]] = {k: [] for k in ("err", "radial", "phi", "kappa", "spacing")}

    def record(result: object, was_alive: np.ndarray) -> None:
        """Each state of the second half, after the step that reached it."""
        if not steps // 2 <= world.steps[0] < steps:
            return
        s = world.sensing.sample
        offset = world.positions - s.nearest
        normal = s.nearest / np.linalg.norm(s.nearest, axis=-1, keepdims=True)
        rec["err"].append(world.sensing.relative_error.copy())
        rec["radial"].append(np.sum(offset * normal, axis=-1))
        rec["phi"].append(s.parameter.copy())
        rec["kappa"].append(curvature(s.parameter))
        rec["spacing"].append(np.where(living_pairs(world.alive), pair_distances(world.positions), np.inf).min(axis=-1))

    run_episodes(world, make_any_policy(spec, world, seed=5), seed=5, on_step=record)
    return world, {k: np.array(v).reshape(len(v), -1) for k, v in rec.items()}


print("| policy | mean | radial share | inside | corr curvature | per step | corr speed | corr spacing | near / alone | speed | worst 3: error (radial, spacing) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for spec in sys.argv[1:]:
    world, r = second_half(spec)
    err, radial = r["err"].mean(0), r["radial"].mean(0)
    offset2 = (r["err"] * world.config.target.radius) ** 2
    share = np.mean(np.where(offset2 > 0, r["radial"] ** 2 / np.maximum(offset2, 1e-30), 0.0))
    _, d1, _ = viviani_curve(r["phi"][1:])
    dphi = np.abs(np.diff(np.unwrap(r["phi"], axis=0), axis=0))
    dphi[dphi > 0.5] = 0.0  # a switch of branch at the curve's crossing (phi = 0 and pi meet at (1, 0, 0)), not travel
    arc = dphi * np.linalg.norm(d1, axis=-1) * world.config.target.radius
    speed = arc.mean(0) / world.config.dt
    corr = {k: np.corrcoef(err, v)[0, 1] for k, v in (("kappa", r["kappa"].mean(0)), ("speed", speed),
                                                       ("spacing", r["spacing"].mean(0)))}
    near = r["spacing"] < world.config.sensing_radius
    split = f"{100 * r['err'][near].mean():.2f}% / {100 * r['err'][~near].mean():.2f}% ({100 * near.mean():.0f}% near)"
    worst = np.argsort(err)[::-1][:3]
    print(f"| {spec} | {100 * err.mean():.2f}% | {share:.2f} | {int((radial < 0).sum())} | {corr['kappa']:+.2f} | {np.corrcoef(r['err'].ravel(), r['kappa'].ravel())[0, 1]:+.2f} | "
          f"{corr['speed']:+.2f} | {corr['spacing']:+.2f} | {split} | {np.median(speed):.2f} | "
          + "; ".join(f"{100 * err[i]:.2f}% ({radial[i]:+.4f}, {r['spacing'].mean(0)[i]:.3f})" for i in worst) + " |")
