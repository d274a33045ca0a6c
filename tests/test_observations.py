"""The observation table is written once (:mod:`swarm_env.observations`); the PettingZoo manual
shows it and the site's PettingZoo guide (docs/guides/pettingzoo-gymnasium-sb3.md, which the README links) holds a
checked copy."""

from __future__ import annotations

import inspect
from pathlib import Path

import numpy as np
import pytest

from swarm_env import World, boundary_v1, make_config, observations
from swarm_env.observations import observation_table

README = Path(__file__).resolve().parents[1] / "docs" / "guides" / "pettingzoo-gymnasium-sb3.md"
MARKER = "<!-- the table of swarm_env/observations.py"


def _names(table: str) -> list[str]:
    return [row.split("|")[1].strip().strip("`") for row in table.splitlines()[2:]]


def test_the_table_names_every_block_in_layout_order():
    """Every block an env can have (links with message ages, a curve target, proximity), in
    the order of the flat vector."""
    everything = make_config("paper_3d_curve", message_loss=0.2, observe_difference=True).observation_layout()
    assert _names(observation_table()) == list(everything)
    assert set(observations.BLOCKS) <= set(everything)


def test_the_readme_copy_is_the_table():
    lines = README.read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(MARKER)) + 1
    end = next(i for i in range(start, len(lines)) if not lines[i].startswith("|"))
    expected = observation_table(markdown=True)
    assert "\n".join(lines[start:end]) == expected, (
        f"{README.name}'s observation table differs from swarm_env/observations.py; replace it with:\n" + expected
    )


def test_the_pettingzoo_manual_shows_the_table_and_holds_no_copy():
    assert observation_table() in boundary_v1.__doc__
    source = inspect.getsource(boundary_v1)
    assert "| ``C`` |" not in source and "| name | size | meaning |" not in source


def test_markdown_drops_the_roles_and_double_backticks():
    markdown = observation_table(markdown=True)
    assert "``" not in markdown and ":mod:" not in markdown
    assert "`swarm_env.topology`" in markdown


@pytest.mark.parametrize("scenario", ["paper_2d_swarm", "paper_3d_curve", "paper_3d_surface", "paper_2d_expanding"])
@pytest.mark.parametrize("fused", [True, False])
def test_the_paper_information_set_is_the_full_one_without_its_withheld_blocks(scenario: str, fused: bool) -> None:
    """observe="paper" (every scenario): the blocks of the full observation but grad_C0, with the
    same values, on both step paths; the curve blocks stay (the paper's agents are given the
    prescribed curve)."""
    worlds = {o: World(make_config(scenario, observe=o), num_envs=2) for o in ("full", "paper")}
    rng = np.random.default_rng(0)
    for w in worlds.values():
        w.fused = fused
        w.reset(seed=3)
    full, paper = worlds["full"], worlds["paper"]
    for _ in range(5):
        actions = rng.normal(size=(2, full.n_agents, full.dim))
        for w in worlds.values():
            w.step(actions)
    assert list(paper.layout) == [b for b in full.layout if b != "grad_C0"]
    keep = np.concatenate([np.arange(s.start, s.stop) for b, s in full.layout.items() if b in paper.layout])
    np.testing.assert_array_equal(full.observe()[..., keep], paper.observe())
    with pytest.raises(ValueError, match=r"observe must be one of \('full', 'paper'\), got 'all'"):
        make_config(scenario, observe="all")
