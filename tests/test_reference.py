"""Every scenario and fault variant reproduces its reference trajectory, on the fused and the staged
path (see ``tests/reference.py``): bit for bit on the platform the references were recorded on, to
1e-9 of each array's size elsewhere (numpy's and numba's floating point depends on the CPU); the
flags bit for bit everywhere."""

from __future__ import annotations

import json

import pytest

from reference import CASES, DATA, FLOAT_KEYS, platform, record

REFERENCE = json.loads(DATA.read_text())
SAME_PLATFORM = REFERENCE["platform"] == platform()
TOLERANCE = 1e-9


def close(a: float, b: float, scale: float) -> bool:
    """Fingerprints equal to the tolerance of ``tests/reference.py``'s table."""
    return abs(a - b) <= TOLERANCE * scale + 1e-12


@pytest.mark.parametrize("fused", [True, False], ids=["fused", "staged"])
@pytest.mark.parametrize(("label", "scenario", "overrides"), CASES, ids=[c[0] for c in CASES])
def test_trajectory_matches_reference(label: str, scenario: str, overrides: dict, fused: bool) -> None:
    got, want = record(scenario, overrides, fused=fused), REFERENCE["cases"][label]
    assert set(got) == set(want), f"{label}: recorded {sorted(set(got) ^ set(want))} on one side only"
    for key, records in want.items():
        assert len(got[key]) == len(records), f"{label}: {key} has {len(got[key])} samples, not {len(records)}"
        if key.startswith("fingerprint:"):
            for step, ((a, size), (b, scale)) in enumerate(zip(got[key], records)):
                assert close(a, b, scale) and abs(size - scale) <= 0.01 * scale + 1e-12, (
                    f"{label}: {key} differs from the reference at sample {step}: {a!r} (size {size:.3g}) "
                    f"against {b!r} (size {scale:.3g})"
                )
        elif SAME_PLATFORM or key not in FLOAT_KEYS:
            for step, (a, b) in enumerate(zip(got[key], records)):
                assert a == b, f"{label}: {key} differs from the reference first at sample {step}"


def test_reference_detects_a_change() -> None:
    """A different action sequence (a different scenario parameter) gives different digests and
    fingerprints beyond the tolerance."""
    label, scenario, overrides = CASES[3]
    got, want = record(scenario, {**overrides, "v_max": 49.0}), REFERENCE["cases"][label]
    assert got["positions"] != want["positions"]
    assert not all(close(a, b, s) for (a, _), (b, s) in zip(got["fingerprint:positions"], want["fingerprint:positions"]))


def test_the_fingerprint_passes_platform_noise_and_sees_one_value_move() -> None:
    """The tolerance passes a few ulp on every value (what another CPU gives) and sees one value
    of an observation's 2 000 moved by 1e-4 of its size."""
    import numpy as np

    from reference import _fingerprint

    x = np.random.default_rng(0).normal(size=(2, 25, 40))
    base, scale = _fingerprint(x)
    noisy = x * (1 + 4 * np.finfo(float).eps * np.random.default_rng(1).choice([-1, 1], x.shape))
    assert close(_fingerprint(noisy)[0], base, scale)
    moved = x.copy()
    moved[1, 7, 3] += 1e-4 * abs(moved[1, 7, 3])
    assert not close(_fingerprint(moved)[0], base, scale)


def test_the_observation_fingerprint_ignores_the_order_of_proximity_slots_only():
    """Two proximity slots trading places (a tie broken the other way) leave the observation's
    fingerprint; x trading places with y in a slot, or two link slots trading places, move it."""
    import numpy as np

    from reference import _fingerprint, _slots_in_any_order
    from swarm_env import World, make_config

    world = World(make_config("paper_2d_swarm", start_jitter=0.05), num_envs=2)
    world.reset(seed=3)
    obs, layout = world.observe().copy(), world.layout
    base, scale = _fingerprint(_slots_in_any_order(obs, layout))
    rel = obs[..., layout["proximity_rel"]].reshape(2, 25, -1, 2)

    def with_rel(new_rel: np.ndarray) -> np.ndarray:
        out = obs.copy()
        out[..., layout["proximity_rel"]] = new_rel.reshape(2, 25, -1)
        return out

    swapped_slots = rel.copy()
    swapped_slots[1, 4, [0, 1]] = rel[1, 4, [1, 0]]
    assert close(_fingerprint(_slots_in_any_order(with_rel(swapped_slots), layout))[0], base, scale)
    swapped_xy = rel.copy()
    swapped_xy[1, 4, 0] = rel[1, 4, 0, ::-1]
    assert not close(_fingerprint(_slots_in_any_order(with_rel(swapped_xy), layout))[0], base, scale)
    links = obs.copy()
    c = links[..., layout["link_C"]]
    links[..., layout["link_C"]] = c[..., ::-1]
    assert not close(_fingerprint(_slots_in_any_order(links, layout))[0], base, scale)
