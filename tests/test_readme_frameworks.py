"""The "Frameworks" examples (moved from the README to the site's guide, docs/guides/frameworks.md) run
as written (each skipped when its framework is missing)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "docs" / "guides" / "frameworks.md"


def _section() -> str:
    return README.read_text()


BLOCKS = re.findall(r"```python\n(.*?)```", _section(), flags=re.S)
# the package each example needs beyond the core (by what it imports)
NEEDS = {"supersuit": "supersuit", "rllib": "ray", "torchrl": "torchrl", "benchmarl": "benchmarl"}


def test_the_section_has_an_example_per_framework():
    joined = "\n".join(BLOCKS)
    for needle in ("vector_env", "supersuit", "train_rllib", "torchrl_env", "PettingZooWrapper", "Experiment"):
        assert needle in joined


@pytest.mark.parametrize("code", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_example_runs(code, tmp_path, monkeypatch):
    for word, module in NEEDS.items():
        if word in code and importlib.util.find_spec(module) is None:
            pytest.skip(f"needs {module}")
    monkeypatch.chdir(tmp_path)  # runs/..., BenchMARL's experiment folder
    exec(compile(code, f"README.md:Frameworks:{BLOCKS.index(code)}", "exec"), {"__name__": "readme"})
