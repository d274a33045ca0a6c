"""The project's layers, read from the source: agents/ has no import cycle (counting imports inside
functions and the registry's lazy ones) and no private name crosses its modules; the core package
imports nothing above it; the command line sits above what it dispatches to; and the backends'
modules import their frameworks only when they train or load."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules(package: str, root: Path = ROOT) -> dict[str, Path]:
    """Every module of ``package`` (its ``*.py`` files, subpackages included) by dotted name."""
    return {module_name(p, root): p for p in sorted((root / package).rglob("*.py"))}


def imports(path: Path, known: set[str]) -> list[tuple[str, list[str], int]]:
    """Every import of ``path``, at any depth (imports inside functions too): ``(module, names,
    line)``; ``from pkg import sub`` counts as an import of ``pkg.sub`` when that is in ``known``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [(alias.name, [], node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [alias.name for alias in node.names]
            found.append((node.module, names, node.lineno))
            found += [(f"{node.module}.{n}", [], node.lineno) for n in names if f"{node.module}.{n}" in known]
    return found


def import_graph(mods: dict[str, Path], extra: dict[str, set[str]] | None = None) -> dict[str, set[str]]:
    """Module -> the modules of ``mods`` it imports (itself and its parent packages left out),
    plus the ``extra`` edges."""
    known = set(mods)
    graph = {name: set(extra.get(name, ())) if extra else set() for name in mods}
    for name, path in mods.items():
        for target, _, _ in imports(path, known):
            if target in known and target != name and not name.startswith(target + "."):
                graph[name].add(target)
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as ``[a, b, ..., a]``, or None."""
    state: dict[str, int] = {}  # 1: on the stack, 2: done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state and (cycle := visit(nxt)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def private_imports(mods: dict[str, Path], package: str) -> list[str]:
    """``from package.x import _name`` (or ``from package import _name``) anywhere in ``mods``."""
    bad = []
    for path in mods.values():
        for target, names, line in imports(path, set(mods)):
            if target == package or target.startswith(package + "."):
                bad += [f"{path.name}:{line}: from {target} import {n}" for n in names if n.startswith("_") and n != "__version__"]
    return bad


def upward_imports(mods: dict[str, Path], above: tuple[str, ...]) -> list[str]:
    """Imports in ``mods`` of any package of ``above``."""
    return [
        f"{name}:{line}: {target}"
        for name, path in mods.items()
        for target, _, line in imports(path, set())
        if target.split(".")[0] in above
    ]


def registry_edges() -> dict[str, set[str]]:
    """The registry's lazy imports: agents.backends -> every backend's module."""
    from agents.backends import BACKENDS

    return {"agents.backends": {b.module for b in BACKENDS.values()}}


# ---------------------------------------------------------------------------- the checks themselves
def test_checks_find_what_they_look_for(tmp_path):
    pkg = tmp_path / "agents"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from agents.b import g\n")
    (pkg / "b.py").write_text("from agents import c\n")
    (pkg / "c.py").write_text("import numpy\n\ndef h():\n    from agents.a import _secret\n")
    mods = modules("agents", tmp_path)
    assert find_cycle(import_graph(mods)) == ["agents.a", "agents.b", "agents.c", "agents.a"]
    assert private_imports(mods, "agents") == ["c.py:4: from agents.a import _secret"]
    (pkg / "c.py").write_text("import numpy\n")
    assert find_cycle(import_graph(modules("agents", tmp_path))) is None
    assert find_cycle(import_graph(modules("agents", tmp_path), {"agents.c": {"agents.a"}})) is not None
    core = tmp_path / "core"
    core.mkdir()
    (core / "x.py").write_text("def f():\n    import baselines.laws\n")
    assert upward_imports(modules("core", tmp_path), ("baselines",)) == ["core.x:2: baselines.laws"]


# ---------------------------------------------------------------------------- the project
def test_agents_have_no_import_cycle():
    mods = modules("agents")
    assert {"agents.backends", "agents.runs", "agents.train", "agents.rllib_train", "agents.benchmarl_train"} <= set(mods)
    graph = import_graph(mods, registry_edges())
    assert "agents.train" in graph["agents.backends"] and "agents.runs" in graph["agents.train"]
    assert find_cycle(graph) is None, f"import cycle: {' -> '.join(find_cycle(graph))}"


def test_no_private_name_crosses_agents_modules():
    assert private_imports(modules("agents"), "agents") == []


@pytest.mark.parametrize(
    "package,above",
    [
        ("swarm_env", ("baselines", "agents", "benchmarks", "swarm_cli")),
        ("baselines", ("agents", "benchmarks", "swarm_cli")),
        ("agents", ("benchmarks", "swarm_cli")),
        ("benchmarks", ("swarm_cli",)),
    ],
)
def test_no_package_imports_one_above_it(package, above):
    assert upward_imports(modules(package), above) == []


def test_the_command_is_the_cli_package():
    text = (ROOT / "pyproject.toml").read_text()
    assert 'swarm-env = "swarm_cli:main"' in text and '"swarm_cli*"' in text
    assert not (ROOT / "swarm_env" / "cli.py").exists()


def test_backends_import_their_frameworks_lazily():
    """Importing the registry, the harness, every backend's module and the CLI loads no framework
    (not even torch): they load when a backend trains or loads a run."""
    code = (
        "import sys\n"
        "import agents.backends, agents.evaluate, agents.train, agents.rllib_train, agents.benchmarl_train, swarm_cli\n"
        "heavy = ('ray', 'benchmarl', 'torchrl', 'tensordict', 'hydra', 'stable_baselines3', 'torch')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
