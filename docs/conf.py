"""Sphinx configuration of the swarm_env site.

The stack is Gymnasium's and PettingZoo's: Sphinx, the furo theme and MyST Markdown. The pages
generated from the code (one per registered scenario, the architecture diagram) are written at
build time by ``docs/_ext/swarm_docs.py``; nothing generated is committed.

Build: ``pip install -e ".[docs]"`` then ``sphinx-build -n -W --keep-going -b html docs docs/_build/html``.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # the build draws the scenario pictures and the architecture diagram

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(DOCS / "_ext"))

from swarm_docs import benchmark_pages  # noqa: E402

import swarm_env  # noqa: E402

project = "swarm_env"
author = "the swarm_env authors"
copyright = "2025, the swarm_env authors"
release = version = swarm_env.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "swarm_docs",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"

myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# Every .md under docs/ would otherwise become a page. The result folders of docs/rl, docs/beyond
# and docs/reproduce are the history before the benchmark (each points to its leaderboard) and stay
# out of the site; the guides cite their figures. Of docs/benchmark, the pages `swarm-env benchmark`
# writes (swarm_docs.BENCHMARK_PAGES: leaderboard, report, calibration) are pages of the site when
# they are there, listed by the benchmark guide; any other .md there stays out.
exclude_patterns = [
    "_build",
    "**/_*.md",  # fragments that pages include
    "rl/**",
    "beyond/**",
    "reproduce/**",
    "generalist/**/*.md",  # records of the runs (tables the commands printed), cited by the guide
    "benchmark/**",
    "Thumbs.db",
    ".DS_Store",
]
if benchmark_pages(DOCS):
    exclude_patterns.remove("benchmark/**")
    exclude_patterns += [
        p.relative_to(DOCS).as_posix()
        for p in (DOCS / "benchmark").rglob("*.md")
        if p.relative_to(DOCS).with_suffix("").as_posix() not in benchmark_pages(DOCS)
    ]

# autodoc: the public surface, from the docstrings (the manuals live there). A public object
# without a docstring is a build error (swarm_docs.check_docstring).
autosummary_generate = False  # the API pages are written by swarm_docs (one per module)
autodoc_default_options = {"members": True, "show-inheritance": True, "member-order": "bysource"}
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented"
# a method without its own docstring shows none: the libraries' (Gymnasium's step, dict's pop) are
# written for their own API reference, not this one
autodoc_inherit_docstrings = False
napoleon_custom_sections = [("Class attributes", "params_style")]
napoleon_use_ivar = True  # a class's Attributes: section, not a second description of each field
autodoc_class_signature = "separated"
# the optional frameworks' modules are documented without them installed (the docs venv has only
# the core and the docs extra); their imports are mocked where missing
autodoc_mock_imports = [m for m in ("torchrl", "tensordict", "ray", "benchmarl", "hydra") if importlib.util.find_spec(m) is None]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
add_module_names = False

nitpicky = True
# No intersphinx: the build must work offline (CI machines and the checking browser have no
# internet). References into other projects' APIs are therefore left unresolved on purpose; each
# pattern below names a library whose types appear in signatures and docstrings.
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|torch|gymnasium|gym|pettingzoo|stable_baselines3|tensordict|torchrl|ray|benchmarl|matplotlib|numba|collections|typing|dataclasses|pathlib|os|concurrent|hydra)(\..*)?"),
    (r"py:.*", r"(Any|Callable|Iterable|Iterator|Sequence|Mapping|Path|NDArray|ndarray|ClassVar|Protocol|TypeVar|optional|callable|np\..*)"),
    (r"py:class", r"(int|float|str|bool|dict|list|tuple|type|object|None|True|False|bytes|slice|set|frozenset)"),
    # private helpers (a leading underscore) are not in the reference; a link to one stays text
    (r"py:.*", r"(.*\.)?_[A-Za-z].*"),
]

# public objects allowed to have no docstring: none (every public module, class and function of
# the reference has one; a missing one fails the build, tests/test_docs_extension.py)
swarm_docs_undocumented: frozenset[str] = frozenset()

html_theme = "furo"
html_title = f"swarm_env {release}"
html_static_path = ["_static"]
html_css_files = ["swarm.css"]
html_theme_options = {"navigation_with_keys": True}
html_show_sourcelink = False
html_last_updated_fmt = None
pygments_style = "sphinx"

# the test of every code block of the guides reads the Markdown itself (tests/test_docs_code.py)
os.environ.setdefault("SWARM_DOCS", "1")
