"""Reference trajectories: every scenario and fault variant under fixed action sequences.

A refactor must change no trajectory. :func:`record` steps a :class:`~swarm_env.World` of two envs
through a fixed sequence of velocity commands (random, with speed-clipped bursts, one agent sent out
of the domain, a partial reset) and digests, after every step, the positions, the observation, the
rewards and their terms, the removal and truncation flags and the metrics. ``tests/data/
reference_trajectories.json`` holds the digests of the code they were recorded on;
``tests/test_reference.py`` checks the fused and the staged path against them bit for bit.

A deliberate change of behaviour regenerates them in its own commit, saying why::

    python tests/reference.py
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data" / "reference_trajectories.json"
STEPS = 150
RESET_AT = 100  # env 1 is reset here, as the vector env does when an episode ends

#: (label, scenario, overrides): every named scenario, and the fault and option variants.
CASES: list[tuple[str, str, dict]] = [
    (name, name, {})
    for name in (
        "paper_2d_single", "paper_2d_sparsing", "paper_2d_expanding", "paper_2d_swarm", "paper_2d_time_varying",
        "paper_3d_surface", "paper_3d_curve", "paper_3d_time_varying", "paper_2d_swarm_noisy",
        "paper_2d_swarm_failures", "paper_2d_swarm_lossy", "paper_2d_swarm_lag", "random_field_2d",
        "paper_3d_deforming", "ellipse_2d", "gyre_2d", "random_gyre_2d", "split_merge_2d",
    )
] + [
    ("swarm_no_links_no_proximity", "paper_2d_swarm", {"topology": "none", "proximity_k": 0}),
    ("swarm_leaving", "paper_2d_swarm", {"domain_radius": 2.25}),
    ("swarm_all_faults", "paper_2d_swarm_lossy",
     {"failure_rate": 2.0, "noise_c": 0.01, "noise_grad": 0.05, "actuation_lag": 0.05}),
    ("failures_early", "paper_2d_swarm", {"failure_schedule": ((0.2, 3), (0.5, 4), (0.5, 20))}),
    ("surface_faults", "paper_3d_surface", {"failure_rate": 1.0, "actuation_lag": 0.03, "noise_grad": 0.1}),
    ("surface_lossy", "paper_3d_surface", {"message_loss": 0.4, "domain_radius": 1.3}),
    ("curve_moving_noisy", "paper_3d_curve", {"A0": 0.1, "noise_c": 0.01, "message_loss": 0.2}),
    ("random_field_faults", "random_field_2d", {"noise_c": 0.01, "failure_rate": 1.0, "start_jitter": 0.05}),
    ("swarm_jitter_k8", "paper_2d_swarm", {"start_jitter": 0.05, "proximity_k": 8, "sensing_radius": 1.0}),
    ("gyre_flow_sensed", "gyre_2d", {"observe_flow": True, "topology": "sensed", "noise_c": 0.01}),
    ("split_merge_sensed", "split_merge_2d", {"topology": "sensed", "message_loss": 0.2}),
]

#: The swarm metrics every scenario has (a target may add its own, not recorded here).
METRICS = ("alive", "collisions", "coverage", "max_relative_error", "mean_relative_error", "min_pair_distance")
KEYS = ("positions", "alive", "observation", "rewards", "error", "progress", "collision", "terminated",
        "truncated", "speed_clipped", "failed", "metrics")


def _digest(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:12]


def record(scenario: str, overrides: dict, fused: bool = True) -> dict[str, list[str]]:
    """The digests of one run, per key and step (step 0: after the reset)."""
    from swarm_env import World, make_config

    world = World(make_config(scenario, **{"max_cycles": 120, **overrides}), num_envs=2)
    world.fused = fused
    world.reset(seed=7)
    rng = np.random.default_rng(11)
    out: dict[str, list[str]] = {k: [] for k in KEYS}

    def sample(result=None) -> None:
        out["positions"].append(_digest(world.positions))
        out["alive"].append(_digest(world.alive))
        out["observation"].append(_digest(world.observe()))
        m = world.metrics()
        out["metrics"].append(_digest(*(m[k] for k in METRICS)))
        if result is None:
            return
        out["rewards"].append(_digest(result.rewards))
        for key in ("error", "progress", "collision"):
            out[key].append(_digest(result.terms[key]))
        for key in ("terminated", "truncated", "speed_clipped", "failed"):
            out[key].append(_digest(getattr(result, key)))

    sample()
    for t in range(STEPS):
        if t == RESET_AT:
            world.reset(envs=[1])
            sample()
        actions = rng.normal(0.0, 3.0, world.positions.shape)
        if t % 30 == 5:
            actions *= 40.0  # beyond v_max: the speed clip
        if 20 <= t < 40 and world.n_agents > 1:  # agent 1 of env 0 heads out of the domain
            p = world.positions[0, 1]
            actions[0, 1] = 45.0 * p / max(np.linalg.norm(p), 1e-9)
        sample(world.step(actions))
    return out


def record_all() -> dict[str, dict[str, list[str]]]:
    return {label: record(scenario, overrides) for label, scenario, overrides in CASES}


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(record_all(), indent=0, sort_keys=True) + "\n")
    print(f"wrote {DATA} ({len(CASES)} cases, {STEPS} steps)")
