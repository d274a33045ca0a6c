"""Smoke test of the reproduction harness (baselines.reproduce) on a quick run."""

from __future__ import annotations

import os

from baselines.reproduce import main, reproduce


def test_reproduce_quick_writes_table_and_figures(tmp_path) -> None:
    rows = reproduce(str(tmp_path), progress=False, quick=True)
    assert len(rows) >= 15
    assert {r["scenario"] for r in rows} >= {
        "paper_2d_single",
        "paper_2d_sparsing",
        "paper_2d_expanding",
        "paper_2d_swarm",
        "paper_2d_time_varying",
        "paper_3d_surface",
        "paper_3d_curve",
        "paper_3d_time_varying",
    }
    text = (tmp_path / "results.md").read_text()
    assert "| scenario | claim | paper | faithful | tuned |" in text
    assert "3.6%" in text and "5.3%" in text
    figures = sorted(f for f in os.listdir(tmp_path) if f.startswith("fig") and f.endswith(".png"))
    for k in range(1, 13):
        assert any(f.startswith(f"fig{k:02d}_") for f in figures), f"figure {k} missing"
    assert all((tmp_path / f).stat().st_size > 1000 for f in figures)


def test_main_cli(tmp_path, capsys) -> None:
    assert main(["--out", str(tmp_path / "out"), "--quick", "--no-progress"]) == 0
    assert "wrote" in capsys.readouterr().out
    assert (tmp_path / "out" / "results.md").exists()
