"""The site's generator, ``docs/_ext/swarm_docs.py``, without a full build of the site.

- A newly registered scenario gets its page (observation table, parameters) and its line in the
  scenarios' index from :func:`swarm_docs.write_scenario_pages`, and leaves the registry as it was.
- A public object whose docstring is deleted is named by the build's check
  (:func:`swarm_docs.docstring_problem`), and fails a real (small) Sphinx build under ``-W``; the
  allow-list of undocumented objects in ``docs/conf.py`` is empty.
- The pages ``swarm-env benchmark`` writes are listed by the benchmark guide when they are there,
  and their links to files that are no page of the site are made safe for the nitpicky build.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

pytest.importorskip("sphinx")
import swarm_docs  # noqa: E402

import swarm_env.scenarios as scenarios  # noqa: E402
from swarm_env import Scenario, make_config  # noqa: E402
from swarm_env.targets import CircleTarget  # noqa: E402


# ---------------------------------------------------------------------------- scenario pages
def test_a_registered_scenario_gets_its_page_and_the_registry_is_left_clean(tmp_path, monkeypatch):
    before = scenarios.list_scenarios()
    with monkeypatch.context() as m:
        m.setattr(scenarios, "_SCENARIOS", dict(scenarios._SCENARIOS))  # restored on leaving

        @scenarios.register_scenario
        def docs_probe_2d() -> Scenario:
            """A throwaway scenario of the docs' test: the paper's swarm on a circle of radius 1.7."""
            return Scenario(name="docs_probe_2d", target=CircleTarget(target_radius=1.7))

        names = swarm_docs.write_scenario_pages(None, tmp_path, draw=False)
        assert names[-1] == "docs_probe_2d" and names[:-1] == before

    assert scenarios.list_scenarios() == before and "docs_probe_2d" not in scenarios._SCENARIOS
    page = (tmp_path / "docs_probe_2d.md").read_text()
    assert page.startswith("# docs_probe_2d\n") and "A throwaway scenario of the docs' test" in page
    # the observation table of its own layout: every block, with its slice
    config = make_config(Scenario(name="docs_probe_2d", target=CircleTarget(target_radius=1.7)))
    layout = config.observation_layout()
    assert "| name | slice | size | meaning |" in page
    for block, sl in layout.items():
        assert f"| `{block}` | `{sl.start}:{sl.stop}` | {sl.stop - sl.start} |" in page, block
    # every parameter of every part, with this scenario's value
    assert "| keyword | here | default | rule | part |" in page
    assert re.search(r"^\| `target_radius` \| `1\.7` \| .* \| target `circle` ", page, re.M)
    for slot, part in config.parts().items():
        for name in part.params():
            assert f"| `{name}` |" in page, (slot, name)
    assert "## Version history" in page and "## Action and reward" in page
    # the index lists it and its toctree includes it; every other scenario keeps its page
    index = (tmp_path / "index.md").read_text()
    assert "| [docs_probe_2d](docs_probe_2d.md) |" in index and "\ndocs_probe_2d\n" in index
    assert {p.stem for p in tmp_path.glob("*.md")} == {*before, "docs_probe_2d", "index"}

    # built again once it is gone, its page goes too
    swarm_docs.write_scenario_pages(None, tmp_path, draw=False)
    assert not (tmp_path / "docs_probe_2d.md").exists()
    assert "docs_probe_2d" not in (tmp_path / "index.md").read_text()


# ---------------------------------------------------------------------------- docstrings
def test_the_check_names_a_public_object_without_a_docstring():
    name = "swarm_env.vector.critic_state_size"
    problem = swarm_docs.docstring_problem("function", name, ["", "  "])
    assert problem is not None and name in problem and "no docstring" in problem
    assert swarm_docs.docstring_problem("function", name, ["The width of the block."]) is None
    assert swarm_docs.docstring_problem("function", name, [], frozenset({name})) is None  # allowed
    assert swarm_docs.docstring_problem("function", "swarm_env.vector._private", []) is None
    assert swarm_docs.docstring_problem("method", "swarm_env.world.World.step", []) is None


def test_the_allow_list_of_undocumented_objects_is_empty():
    tree = ast.parse((ROOT / "docs" / "conf.py").read_text())
    values = [n.value for n in ast.walk(tree) if isinstance(n, ast.Assign | ast.AnnAssign)
              and any(getattr(t, "id", None) == "swarm_docs_undocumented" for t in getattr(n, "targets", None) or [n.target])]
    assert len(values) == 1 and ast.unparse(values[0]) == "frozenset()"


def _small_build(tmp_path: Path) -> tuple[int, list[str]]:
    """A Sphinx build (``-W --keep-going``) of one autodoc page of :mod:`swarm_env.vector` with the
    extension, in this process (so a monkeypatched docstring is what autodoc reads): its exit
    status and its warnings."""
    from io import StringIO

    from sphinx.application import Sphinx
    from sphinx.util.docutils import docutils_namespace, patch_docutils

    src = tmp_path / "src"
    src.mkdir(parents=True)
    (src / "conf.py").write_text(
        f"import sys\nsys.path.insert(0, {str(ROOT / 'docs' / '_ext')!r})\n"
        "extensions = ['sphinx.ext.autodoc', 'swarm_docs']\n"
        "swarm_docs_generate = False\nautodoc_typehints = 'none'\n"
    )
    (src / "index.rst").write_text(
        "vector\n======\n\n.. autofunction:: swarm_env.vector.critic_state_size\n\n"
        ".. autofunction:: swarm_env.vector.critic_state_block\n"
    )
    warnings = StringIO()
    with patch_docutils(src), docutils_namespace():  # each build registers its nodes afresh
        app = Sphinx(str(src), str(src), str(tmp_path / "out"), str(tmp_path / "doctrees"), "html",
                     status=None, warning=warnings, freshenv=True, warningiserror=True, keep_going=True)
        app.build()
    return app.statuscode, [line for line in warnings.getvalue().splitlines() if "WARNING" in line or "ERROR" in line]


def test_deleting_a_public_docstring_fails_the_build(tmp_path, monkeypatch):
    import swarm_env.vector as vector

    assert _small_build(tmp_path / "with") == (0, [])
    monkeypatch.setattr(vector.critic_state_size, "__doc__", None)
    status, warnings = _small_build(tmp_path / "without")
    assert status != 0 and len(warnings) == 1, (status, warnings)
    assert "public function swarm_env.vector.critic_state_size has no docstring" in warnings[0]


# ---------------------------------------------------------------------------- benchmark pages
def test_the_benchmark_pages_are_listed_when_they_are_there(tmp_path):
    docs = tmp_path / "docs"
    (docs / "benchmark").mkdir(parents=True)
    assert swarm_docs.benchmark_pages(docs) == []
    assert "Not yet measured" in swarm_docs.leaderboard_fragment(docs)
    (docs / "benchmark" / "leaderboard.md").write_text("# Leaderboard\n\n[the report](report.md)\n")
    (docs / "benchmark" / "report.md").write_text("# Report\n\n![profiles](profiles.png)\n")
    (docs / "benchmark" / "intervals.png").write_bytes(b"png")
    (docs / "benchmark" / "profiles.png").write_bytes(b"png")
    assert swarm_docs.benchmark_pages(docs) == ["benchmark/leaderboard", "benchmark/report"]
    fragment = swarm_docs.leaderboard_fragment(docs)
    assert "```{toctree}" in fragment and "../benchmark/leaderboard\n../benchmark/report\n" in fragment
    assert "../benchmark/intervals.png" in fragment  # shown by no page, so the guide shows it
    assert "../benchmark/profiles.png" not in fragment  # the report shows it already


def test_benchmark_links_that_are_no_page_become_downloads_or_text(tmp_path):
    docs = tmp_path / "docs"
    (docs / "benchmark").mkdir(parents=True)
    (docs / "benchmark" / "results.json").write_text("{}")
    (docs / "benchmark" / "intervals.png").write_bytes(b"png")
    page = docs / "benchmark" / "leaderboard.md"
    text = (
        "[the report](report.md) [calibration](calibration.md#x) [the data](results.json) "
        "[the code](../../agents/benchmark/run.py) [web](https://example.org/a.md) [top](#top) "
        "![intervals](intervals.png) ![missing](nothing.png)"
    )
    fixed = swarm_docs.benchmark_links(text, page, docs, {"benchmark/leaderboard", "benchmark/report"})
    assert "[the report](report.md)" in fixed  # a page of the site
    assert "[calibration]" not in fixed and "calibration" in fixed  # not a page here: text
    assert "{download}`the data <results.json>`" in fixed
    assert "[the code]" not in fixed and "the code" in fixed  # outside docs/: text
    assert "[web](https://example.org/a.md)" in fixed and "[top](#top)" in fixed
    assert "![intervals](intervals.png)" in fixed and "*missing*" in fixed
