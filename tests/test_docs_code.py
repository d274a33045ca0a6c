"""Every code block of the site's getting-started page and guides runs as written.

A block runs unless the line before it is ``<!-- no-test: REASON -->`` (a long training run, a
command that needs a cluster); the reason is required and shown. Python blocks run in one fresh
namespace each; bash blocks run with ``bash -euo pipefail`` in a temporary directory, with the
repository's ``docs`` reachable as ``$SWARM_REPO/docs``. A block whose framework is not installed
is skipped, as in :mod:`tests.test_readme_frameworks`.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "docs" / "getting-started.md", *sorted((ROOT / "docs" / "guides").glob("[!_]*.md"))]
FENCE = re.compile(r"(?:<!-- no-test: (?P<reason>.*?) -->\n)?^```(?P<lang>python|bash)\n(?P<code>.*?)^```$", re.S | re.M)
# the package each example needs beyond the core (by what it imports or runs)
NEEDS = {
    "supersuit": "supersuit",
    "rllib": "ray",
    "torchrl": "torchrl",
    "benchmarl": "benchmarl",
    "mpe2": "mpe2",
    "vmas": "vmas",
}


def blocks() -> list:
    found = []
    for page in PAGES:
        text = page.read_text()
        for i, m in enumerate(FENCE.finditer(text)):
            line = text.count("\n", 0, m.start("code"))
            marks = () if m.group("reason") is None else (pytest.mark.skip(reason=f"no-test: {m.group('reason')}"),)
            found.append(
                pytest.param(
                    m.group("lang"), m.group("code"), f"{page.relative_to(ROOT)}:{line}", id=f"{page.stem}-{i}-{m.group('lang')}", marks=marks
                )
            )
    return found


BLOCKS = blocks()


def test_the_pages_have_blocks_and_every_skip_says_why():
    assert len(BLOCKS) >= 10
    for page in PAGES:
        for reason in re.findall(r"<!-- no-test:(.*?)-->", page.read_text()):
            assert reason.strip(), f"{page}: a no-test marker without a reason"
    runnable = [b for b in BLOCKS if not b.marks]
    assert any(b.values[0] == "bash" for b in runnable) and any(b.values[0] == "python" for b in runnable)


@pytest.mark.parametrize(("lang", "code", "where"), BLOCKS)
def test_block_runs(lang, code, where, tmp_path, monkeypatch):
    for word, module in NEEDS.items():
        if word in code and importlib.util.find_spec(module) is None:
            pytest.skip(f"needs {module}")
    monkeypatch.chdir(tmp_path)  # runs/..., demo/...
    if lang == "python":
        # a real module, so that a dataclass defined in the block can find its own namespace
        module = types.ModuleType("docs_block")
        monkeypatch.setitem(sys.modules, "docs_block", module)
        exec(compile(code, where, "exec"), module.__dict__)
        return
    env = {**os.environ, "SWARM_REPO": str(ROOT), "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}"}
    done = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{where} failed ({done.returncode}):\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
