"""Reference trajectories: every scenario and fault variant under fixed action sequences.

A refactor must change no trajectory. :func:`record` steps a :class:`~swarm_env.World` of two envs
through a fixed sequence of velocity commands (random, with speed-clipped bursts, one agent sent out
of the domain, a partial reset) and keeps, after every step, two things of each of the positions,
the observation, the rewards and their terms, the removal and truncation flags and the metrics:

| record | what it is | compared |
| --- | --- | --- |
| digest | sha256 of the bytes | bit for bit, on the platform the references were recorded on |
| fingerprint | ``sum(w * x)`` with fixed pseudo-random weights ``w``, and ``sum(abs(w * x))`` (float arrays only; the proximity slots in any order) | to 1e-9 of the second plus 1e-12, on any other platform |

Why two: numpy picks its ``sin``, ``cos``, ``exp`` and ``arctan2`` loops by CPU (SVML on AVX-512
machines, libm elsewhere) and numba compiles for the host CPU, so the same code and versions give
results a few ulp apart on different machines. :func:`platform` names what the bits depend on;
``tests/data/reference_trajectories.json`` holds it with the records of the code they were recorded
on, and ``tests/test_reference.py`` compares bit for bit where it matches and by fingerprint where it
does not. The flags (booleans) are compared bit for bit everywhere. The fingerprint's tolerance is
relative to the whole array (about 5e-7 on an observation's 2 000 values of order 0.1-1): it sees a
change a refactor makes to a trajectory, not one to the last digits of a small block.

A deliberate change of behaviour regenerates them in its own commit, saying why::

    python tests/reference.py
"""

from __future__ import annotations

import hashlib
import json
import platform as _platform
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


def _fingerprint(*arrays: np.ndarray) -> tuple[float, float]:
    """``(sum(w * x), sum(abs(w * x)))`` over the values of ``arrays`` laid end to end (non-finite
    values as fixed numbers), with weights in [1, 2) drawn from a fixed seed: a change of any value,
    or two values trading places, moves it."""
    x = np.concatenate([np.nan_to_num(np.asarray(a, dtype=np.float64), nan=7.0, posinf=11.0, neginf=-11.0).ravel()
                        for a in arrays])
    wx = (1.0 + np.random.default_rng(x.size).random(x.size)) * x
    return float(np.sum(wx)), float(np.sum(np.abs(wx)))


def _slots_in_any_order(obs: np.ndarray, layout: dict[str, slice]) -> np.ndarray:
    """``obs`` ``(E, N, D)`` with its proximity slots replaced by one number each, sorted per agent.

    Agents at equal distances (the start ring) take their slots in an order that a last-bit
    difference may swap. Each slot becomes ``sum(c_j * value_j)`` over its relative position and
    mask (fixed distinct ``c_j``), and these are sorted: a swap of slots leaves the result, a change
    of any value (or of x for y) moves it, and near-equal slots change it only by their difference
    (sorting numbers is continuous). The other blocks stay in place."""
    if "proximity_rel" not in layout:
        return obs
    rel, mask = obs[..., layout["proximity_rel"]].astype(np.float64), obs[..., layout["proximity_mask"]]
    k = mask.shape[-1]
    rel = rel.reshape(obs.shape[:-1] + (k, -1))
    slot = rel @ (1.0 + 0.37 * np.arange(rel.shape[-1])) + 3.1 * mask
    rest = np.delete(obs, np.r_[layout["proximity_rel"], layout["proximity_mask"]], axis=-1)
    return np.concatenate([rest, np.sort(slot, axis=-1)], axis=-1)


#: The keys whose arrays are floats (fingerprinted); the others are flags, compared bit for bit.
FLOAT_KEYS = ("positions", "observation", "rewards", "error", "progress", "collision", "metrics")


def platform() -> dict[str, object]:
    """What the bits of a trajectory depend on besides the code: the machine, the versions of numpy
    and numba, the CPU numba compiles for, and the SIMD loops numpy dispatches to."""
    import llvmlite.binding as llvm
    import numba

    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return {
        "machine": _platform.machine(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "numba_cpu": numba.config.CPU_NAME or llvm.get_host_cpu_name(),
        "numpy_simd": sorted(f for f in __cpu_dispatch__ if __cpu_features__.get(f)),
    }


def record(scenario: str, overrides: dict, fused: bool = True) -> dict[str, list]:
    """The digests of one run, per key and step (step 0: after the reset), and under
    ``"fingerprint:<key>"`` the fingerprints of the float keys (see the module docstring)."""
    from swarm_env import World, make_config

    world = World(make_config(scenario, **{"max_cycles": 120, **overrides}), num_envs=2)
    world.fused = fused
    world.reset(seed=7)
    rng = np.random.default_rng(11)
    out: dict[str, list] = {k: [] for k in KEYS} | {f"fingerprint:{k}": [] for k in FLOAT_KEYS}

    def keep(key: str, *arrays: np.ndarray) -> None:
        out[key].append(_digest(*arrays))
        if key in FLOAT_KEYS:
            if key == "observation":
                arrays = (_slots_in_any_order(arrays[0], world.layout),)
            total, scale = _fingerprint(*arrays)
            out[f"fingerprint:{key}"].append([total, float(f"{scale:.3g}")])  # the scale sets the tolerance

    def sample(result=None) -> None:
        keep("positions", world.positions)
        keep("alive", world.alive)
        keep("observation", world.observe())
        m = world.metrics()
        keep("metrics", *(m[k] for k in METRICS))
        if result is None:
            return
        keep("rewards", result.rewards)
        for key in ("error", "progress", "collision"):
            keep(key, result.terms[key])
        for key in ("terminated", "truncated", "speed_clipped", "failed"):
            keep(key, getattr(result, key))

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


def record_all() -> dict[str, object]:
    """The file's content: the platform and every case's records."""
    return {"platform": platform(),
            "cases": {label: record(scenario, overrides) for label, scenario, overrides in CASES}}


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    DATA.parent.mkdir(exist_ok=True)
    DATA.write_text(json.dumps(record_all(), indent=0, sort_keys=True) + "\n")
    print(f"wrote {DATA} ({len(CASES)} cases, {STEPS} steps)")
