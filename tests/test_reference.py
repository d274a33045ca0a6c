"""Every scenario and fault variant reproduces its reference trajectory bit for bit, on the fused
and the staged path (see ``tests/reference.py``; the digests were recorded before the refactor of
the step into stages)."""

from __future__ import annotations

import json

import pytest

from reference import CASES, DATA, record

REFERENCE = json.loads(DATA.read_text())


@pytest.mark.parametrize("fused", [True, False], ids=["fused", "staged"])
@pytest.mark.parametrize(("label", "scenario", "overrides"), CASES, ids=[c[0] for c in CASES])
def test_trajectory_matches_reference(label: str, scenario: str, overrides: dict, fused: bool) -> None:
    got, want = record(scenario, overrides, fused=fused), REFERENCE[label]
    for key, digests in want.items():
        for step, (a, b) in enumerate(zip(got[key], digests)):
            assert a == b, f"{label}: {key} differs from the reference first at sample {step}"
        assert len(got[key]) == len(digests), f"{label}: {key} has {len(got[key])} samples, not {len(digests)}"


def test_reference_detects_a_change() -> None:
    """A different action sequence (a different scenario parameter) gives different digests."""
    label, scenario, overrides = CASES[3]
    got = record(scenario, {**overrides, "v_max": 49.0})
    assert got["positions"] != REFERENCE[label]["positions"]
