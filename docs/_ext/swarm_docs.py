"""The pages of the swarm_env site that come from the code, written when the build starts.

- ``scenarios/<name>.md``, one per registered scenario (:func:`swarm_env.scenarios.list_scenarios`),
  and ``scenarios/index.md``: a new registered scenario gets its page with no hand edit. Each page
  has a picture drawn by the project's renderer (:class:`swarm_env.render.Renderer`) after a short
  run of the scenario's paired law, the scenario's docstring, the import line, the observation
  table of its own layout, the action and reward terms, every parameter of every part (default,
  rule and part, from the ``param`` declarations), the kinds each slot accepts, the benchmark's
  figures for it (``docs/benchmark/results.json``) and its version history.
- ``_generated/architecture.svg``: the data-flow diagram of the architecture page, drawn with
  matplotlib (no JavaScript, no network, nothing CI does not already install).
- ``guides/_leaderboard.md``: the benchmark's place in its guide: a toctree of the pages
  ``swarm-env benchmark`` wrote into ``docs/benchmark/`` (:data:`BENCHMARK_PAGES`: the leaderboard,
  the report, the calibration) and its figures, when they are there; "not yet measured" otherwise.
  Those pages are the command's own Markdown, read as they are; a link of theirs that is no page
  of the site (``results.json``, a file that is not there) becomes a download or plain text as the
  page is read (:func:`benchmark_links`), so they never break the nitpicky build.

Docstrings: the project's docstrings are reStructuredText with Markdown-style pipe tables; the
tables become ``list-table`` directives as autodoc reads them. A public object documented by the
API reference without a docstring fails the build (a warning under ``-W``).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import inspect
import json
import re
import textwrap
from pathlib import Path
from typing import Any

from sphinx.application import Sphinx
from sphinx.util import logging

from agents.benchmark.report import task_table

logger = logging.getLogger(__name__)

DOCS = Path(__file__).resolve().parents[1]
SCENARIO_DIR = DOCS / "scenarios"
GENERATED = DOCS / "_generated"
BENCHMARK = DOCS / "benchmark"
RESULTS = BENCHMARK / "results.json"
#: the pages ``swarm-env benchmark`` writes (and ``--calibrate``), in the order the site lists them
BENCHMARK_PAGES = ("leaderboard", "report", "calibration")
#: its figures (``agents.benchmark.report``), shown in the benchmark guide when they are there
BENCHMARK_FIGURES = (
    ("intervals.png", "IQM, mean, optimality gap and probability of improvement over the snake, with 95% intervals, per suite"),
    ("profiles.png", "performance profiles: the fraction of (task, episode) normalised scores above each threshold"),
)

#: the metrics the scenario pages show from the benchmark (those of its report's task tables,
#: ``agents.benchmark.run``), and which are fractions (shown as %)


def benchmark_pages(docs: Path = DOCS) -> list[str]:
    """The docnames (``benchmark/leaderboard``, ...) of the benchmark's pages present under ``docs``."""
    return [f"benchmark/{name}" for name in BENCHMARK_PAGES if (docs / "benchmark" / f"{name}.md").is_file()]


# ----------------------------------------------------------------------------- docstrings
_SEPARATOR = re.compile(r"^\s*\|(\s*:?-{3,}:?\s*\|)+\s*$")


def _cells(line: str) -> list[str]:
    body = line.strip()
    body = body[1:] if body.startswith("|") else body
    body = body[:-1] if body.endswith("|") else body
    # a pipe inside a literal (``|x - x_i|``) belongs to the cell
    cells, current, literal, i = [], "", False, 0
    while i < len(body):
        if body.startswith("``", i):
            literal = not literal
            current += "``"
            i += 2
            continue
        if body[i] == "|" and not literal and (i == 0 or body[i - 1] != "\\"):
            cells.append(current.strip())
            current = ""
        else:
            current += body[i]
        i += 1
    cells.append(current.strip())
    return cells


def pipe_tables_to_rst(lines: list[str]) -> list[str]:
    """Markdown pipe tables (a header row, a ``| --- |`` row, body rows) as ``list-table``s."""
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("|") and i + 1 < len(lines) and _SEPARATOR.match(lines[i + 1]):
            indent = line[: len(line) - len(line.lstrip())]
            rows = [_cells(line)]
            i += 2
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            width = max(len(r) for r in rows)
            if out and out[-1].strip():
                out.append("")
            out += [f"{indent}.. list-table::", f"{indent}   :header-rows: 1", ""]
            for row in rows:
                row = row + [""] * (width - len(row))
                out.append(f"{indent}   * - {row[0] or '..'}" if row[0] else f"{indent}   * -")
                for cell in row[1:]:
                    out.append(f"{indent}     - {cell}" if cell else f"{indent}     -")
            out.append("")
            continue
        out.append(line)
        i += 1
    return out


_ITEM = re.compile(r"^(\s*)([-*]|\d+\.)\s+\S")
_FENCE = re.compile(r"^(\s*)```(\w*)\s*$")
_HEADING = re.compile(r"^(\s*)#{1,4}\s+(.*\S)\s*$")


def markdown_isms_to_rst(lines: list[str]) -> list[str]:
    """The Markdown the docstrings use beside reStructuredText: ``## Heading`` lines become bold
    paragraphs, and a list gets the blank lines around it that reStructuredText needs."""
    out: list[str] = []
    item_indent: int | None = None  # the indent of the current list's items
    fence: str | None = None  # the indent of an open ``` fence
    for line in lines:
        opening = _FENCE.match(line)
        if fence is not None:
            if opening and not opening.group(2):
                fence = None
                out.append("")
            else:
                out.append(f"{fence}   {line[len(fence):]}" if line.strip() else "")
            continue
        if opening:
            fence = opening.group(1)
            if out and out[-1].strip():
                out.append("")
            out += [f"{fence}.. code-block:: {opening.group(2) or 'text'}", ""]
            item_indent = None
            continue
        heading = _HEADING.match(line)
        if heading:
            if out and out[-1].strip():
                out.append("")
            out += [f"{heading.group(1)}**{heading.group(2)}**", ""]
            item_indent = None
            continue
        stripped = line.strip()
        indent = len(line) - len(line.lstrip())
        item = _ITEM.match(line)
        if not stripped:
            out.append(line)
            continue
        if item:
            if item_indent is None and out and out[-1].strip():
                out.append("")
            item_indent = indent if item_indent is None or indent < item_indent else item_indent
        elif item_indent is not None and indent <= item_indent:
            if out and out[-1].strip():
                out.append("")
            item_indent = None
        out.append(line)
    return out


def docstring_problem(what: str, name: str, lines: list[str], allowed: frozenset[str] = frozenset()) -> str | None:
    """What is wrong with the docstring ``lines`` autodoc read for the object ``name`` (a
    ``what``: module, class, function...), or None: a public module, class, function or exception
    without a docstring (not in ``allowed``) is named. Methods are left out: many implement a
    documented protocol (``act_batch``, ``evaluate``)."""
    if what not in ("module", "class", "function", "exception") or any(line.strip() for line in lines):
        return None
    if name.rsplit(".", 1)[-1].startswith("_") or name in allowed:
        return None
    return f"public {what} {name} has no docstring (the API reference is built from them)"


def process_docstring(app: Sphinx, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """autodoc's hook: the check of :func:`docstring_problem` (a warning, so an error under ``-W``),
    then the Markdown-isms and pipe tables as reStructuredText, then napoleon's sections."""
    problem = docstring_problem(what, name, lines, app.config.swarm_docs_undocumented)
    if problem:
        logger.warning(problem)
    lines[:] = pipe_tables_to_rst(markdown_isms_to_rst(lines))
    # Google-style sections (Args:, Returns:, Attributes:) of functions and classes; an attribute's
    # or property's first line "X: more" is prose here, which napoleon would read as a type
    if what not in ("attribute", "property", "data"):
        from sphinx.ext.napoleon import _process_docstring

        _process_docstring(app, what, name, obj, options, lines)


def skip_member(app: Sphinx, what: str, name: str, obj: Any, skip: bool, options: Any) -> bool | None:
    """Leave out a method that only overrides a builtin's (``EmptyInfo.clear`` of a read-only
    dict): it has no docstring of its own, and the builtin's is not this project's manual."""
    if what == "class" and callable(obj) and getattr(obj, "__doc__", None) is None:
        if any(name in vars(base) for base in (dict, list, tuple, set, object)):
            return True
    return None


def _existing_object(node: Any, target: str, contnode: Any) -> Any:
    """A reference to a real object the reference does not document (a module constant without a
    doc comment, ``ENV_ID``) is shown as code, unlinked; a name that is no object stays an error."""
    import importlib

    module = node.get("py:module") or ""
    candidates = [f"{module}.{target}"] if module else []
    candidates.append(target)
    for full in candidates:
        parts = full.split(".")
        for cut in range(len(parts) - 1, 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ImportError:
                continue
            try:
                for attr in parts[cut:]:
                    obj = getattr(obj, attr)
            except AttributeError:
                break
            return contnode
    return None


def _owner_class(node: Any) -> Any:
    import importlib

    module, cls = node.get("py:module"), node.get("py:class")
    if not module or not cls:
        return None
    try:
        obj = importlib.import_module(module)
        for attr in cls.split("."):
            obj = getattr(obj, attr)
    except (ImportError, AttributeError):
        return None
    return obj if isinstance(obj, type) else None


def resolve_short_name(app: Sphinx, env: Any, node: Any, contnode: Any) -> Any:
    """A Python reference the docstrings write short (``World.metrics`` from another module,
    ``DEFAULT_EVAL_OVERRIDES`` from a function of its module) resolves to the one documented
    object whose full name ends with it; an ambiguous or unknown one stays a build error."""
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "").lstrip("~.")
    if not target or target.startswith("_"):
        return None
    objects = env.get_domain("py").objects
    owner = _owner_class(node)
    if owner is not None:  # a method of the referring class, defined on one of its bases
        for base in owner.__mro__:
            full = f"{base.__module__}.{base.__qualname__}.{target}"
            if full in objects:
                found = [full]
                break
        else:
            found = []
        if found:
            from sphinx.util.nodes import make_refnode

            entry = objects[found[0]]
            return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, found[0])
    found = [full for full in objects if full == target or full.endswith("." + target)]
    if not found and "." in target:  # a package's re-export: swarm_env.kernels.nearest_k
        package, name = target.rsplit(".", 1)
        found = [full for full in objects if full.startswith(package + ".") and full.endswith("." + name)]
    module = node.get("py:module") or ""
    if len(found) > 1 and module:  # prefer the referring module's own
        local = [full for full in found if full.startswith(module + ".")]
        found = local if len(local) == 1 else found
    if len(found) != 1:
        return _existing_object(node, target, contnode)
    from sphinx.util.nodes import make_refnode

    entry = objects[found[0]]
    return make_refnode(app.builder, node["refdoc"], entry.docname, entry.node_id, contnode, found[0])


def rst_docstring(text: str) -> str:
    """A docstring as reStructuredText for an ``{eval-rst}`` block of a generated page."""
    return "\n".join(pipe_tables_to_rst(markdown_isms_to_rst(inspect.cleandoc(text).splitlines())))


# ----------------------------------------------------------------------------- scenario pages
def _optional(module: str, attr: str) -> Any:
    """``module.attr``, or None while the interface has not landed."""
    try:
        mod = __import__(module, fromlist=[attr])
    except ImportError:
        return None
    return getattr(mod, attr, None)


def _observation_meanings() -> dict[str, tuple[str, str]]:
    from swarm_env.observations import observation_table

    rows = {}
    for row in observation_table(markdown=True).splitlines()[2:]:
        cells = _cells(row)
        rows[cells[0].strip("`")] = (cells[1], cells[2])
    return rows


def _paper_column() -> dict[str, str]:
    """The "paper" column of the scenario table in :mod:`swarm_env.scenarios`' docstring."""
    import swarm_env.scenarios as scenarios

    found = {}
    for line in (scenarios.__doc__ or "").splitlines():
        if line.startswith("| ``"):
            cells = _cells(line)
            found[cells[0].strip("`")] = cells[2].replace("``", "`")
    return found


def _md(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _value(value: Any) -> str:
    if isinstance(value, float) and value == float("inf"):
        return "`inf`"
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"`{text}`".replace("|", "\\|")


def render_picture(name: str, path: Path) -> None:
    """The scenario after a short run of its paired law (the snake on a ring, the gradient law
    otherwise; the start alone if neither acts on it), drawn by :class:`swarm_env.render.Renderer`."""
    import matplotlib.pyplot as plt
    import numpy as np

    from swarm_env import World, make_config
    from swarm_env.episodes import run_episodes
    from swarm_env.render import Renderer

    world = World(make_config(name))
    trails = None
    try:
        from baselines import make_policy

        policy = None
        for law in ("snake", "gradient-tangent"):
            try:
                policy = make_policy(law, world)
                break
            except (ValueError, TypeError):
                continue
        if policy is None:
            raise ValueError("no law acts on it")
        steps = min(200, int(world.config.max_cycles))
        record = run_episodes(world, policy, seed=0, steps=steps)
        positions = np.asarray(record.positions)[:, 0]
        trails = [positions[:, i] for i in range(positions.shape[1])]
    except Exception as exc:  # the start alone: the page still gets its picture
        logger.info("scenario %s: drawing the start only (%s)", name, exc)
        world.reset(seed=0)
    ax = Renderer(world, size=(4.2, 4.2), dpi=90).draw(trails=trails)
    path.parent.mkdir(parents=True, exist_ok=True)
    ax.figure.savefig(path, bbox_inches="tight")
    plt.close(ax.figure)


def _results() -> dict | None:
    if not RESULTS.exists():
        return None
    try:
        data = json.loads(RESULTS.read_text())
    except (OSError, ValueError) as exc:
        logger.warning("docs/benchmark/results.json is not readable JSON: %s", exc)
        return None
    return data if isinstance(data, dict) else None


def baseline_section(name: str, results: dict | None) -> list[str]:
    out = ["## Baseline figures", ""]
    if results is None:
        return out + [
            "Not yet measured: the benchmark's results (`docs/benchmark/results.json`, written by "
            "`swarm-env benchmark`) are not in this checkout. See {doc}`../guides/benchmark`.",
            "",
        ]
    tasks = {k: v for k, v in (results.get("tasks") or {}).items() if isinstance(v, dict) and v.get("scenario") == name}
    if not tasks:
        return out + [f"Not yet measured: no task of the benchmark runs `{name}` (suite {results.get('suite', '?')!s}).", ""]
    out += [
        f"From `docs/benchmark/results.json` (package {results.get('package_version', '?')}, commit "
        f"`{str(results.get('git_commit', '?'))[:10]}`, {results.get('created', '?')})"
        + (", **a quick smoke run, not a result**" if results.get("quick") else "")
        + ". Each figure is the mean over the task's held-out episodes with its 95% interval `[low, high]`; "
        "errors are relative to the boundary's size, over all agents; *error in window* is over the task's "
        "window (the paper's claim window, else the second half). {doc}`../guides/benchmark` has the protocol.",
        "",
    ]
    for task, spec in tasks.items():
        runs = spec.get("results") or {}
        overrides = spec.get("overrides") or {}
        over = ", ".join(f"`{k}={v!r}`" for k, v in overrides.items()) or "none"
        steps = next((r["steps"] for r in runs.values() if r.get("status") == "ok"), "?")
        out += [
            f"**{_md(task)}** (suite `{spec.get('suite', '?')}`): {spec.get('episodes', '?')} episodes of {steps} "
            f"steps, seed {spec.get('seed', '?')}, scenario version {spec.get('scenario_version', '?')}, overrides {over}.",
            "",
            *task_table(spec),  # the benchmark report's own table of the task
            "",
        ]
    return out


def _slot_kinds(config: Any) -> dict[str, dict[str, str | None]]:
    """slot -> kind -> None (accepted) or the refusal, from :mod:`swarm_env.compat` when it is there."""
    accepted_kinds = _optional("swarm_env.compat", "accepted_kinds")
    if accepted_kinds is not None:
        try:
            return {str(k): dict(v) for k, v in accepted_kinds(config).items()}
        except Exception as exc:
            logger.warning("swarm_env.compat.accepted_kinds(%s) failed: %s", config.name, exc)
    return {}


def scenario_page(name: str, image: str, results: dict | None, paper: dict[str, str]) -> str:
    from swarm_env.parts import KINDS
    from swarm_env.scenarios import _lookup, make_config

    fn = _lookup(name)
    config = make_config(name)
    parts = config.parts()
    doc = fn.__doc__ or ""
    if not doc.strip():
        logger.warning("scenario %s has no docstring (its page is built from it)", name)
    dim, n = config.agents.dim, config.agents.n_agents
    meanings = _observation_meanings()
    layout = config.observation_layout()
    version = _optional("swarm_env.versions", "scenario_version")
    history = _optional("swarm_env.versions", "version_history")
    env_id = _optional("swarm_env.versions", "ENV_ID") or "swarm_env/Boundary-v3"
    central_id = env_id.replace("Boundary-", "BoundaryCentral-")

    lines = [
        f"# {name}",
        "",
        "```{eval-rst}",
        rst_docstring(doc) if doc.strip() else "(no docstring)",
        "```",
        "",
        f":::{{figure}} {image}",
        ":class: scenario-figure",
        f":alt: {name} drawn by swarm_env.render",
        "",
        f"`{name}` after a short run of its paired law, drawn by the project's renderer at build time "
        "(dashed: the target; black: the agents; lines: their trails).",
        ":::",
        "",
        "| | |",
        "| --- | --- |",
        f"| paper | {_md(paper.get(name, 'see the description above'))} |",
        f"| agents | {n} in {dim}D, `dt = {config.agents.dt}`, `v_max = {config.agents.v_max}` |",
        f"| episode | `max_cycles = {config.max_cycles}` steps |",
        "| parts | " + ", ".join(f"{slot} `{getattr(p, 'kind', '') or p.family}`" for slot, p in parts.items()) + " |",
        f"| defined in | `{fn.__module__}.{fn.__name__}` |",
        f"| version | {version(name) if version else 'not yet versioned'} |",
        "",
        "## Import",
        "",
        "```python",
        "import swarm_env",
        "",
        f'env = swarm_env.parallel_env("{name}")                 # PettingZoo ParallelEnv',
        f'aec = swarm_env.env("{name}")                          # PettingZoo AEC',
        f'venv = swarm_env.vector_env("{name}", num_envs=8)      # SB3 VecEnv, one slot per agent',
        "",
        "import gymnasium, pettingzoo",
        f'penv = pettingzoo.make("parallel", "{env_id}", scenario="{name}")',
        f'genv = gymnasium.make("{central_id}", scenario="{name}")',
        "```",
        "",
        "## Observation",
        "",
        f"Per agent, float32, {sum(s.stop - s.start for s in layout.values())} values in this order "
        f"(`env.obs_layout` maps each name to its slice); `observe=\"{config.observation.kind}\"`.",
        "",
        "| name | slice | size | meaning |",
        "| --- | --- | --- | --- |",
    ]
    for block, sl in layout.items():
        size = sl.stop - sl.start
        meaning = meanings.get(block, ("", "a block this scenario's parts add"))[1]
        lines.append(f"| `{block}` | `{sl.start}:{sl.stop}` | {size} | {_md(meaning)} |")
    reward = parts.get("reward")
    weights = (
        ", ".join(f"`{k} = {getattr(reward, k)!r}`" for k in reward.params()) if reward is not None else "(no reward part)"
    )
    lines += [
        "",
        "## Action and reward",
        "",
        f"Action: each agent's velocity in R^{dim} (a `Box` of shape `({dim},)`), its norm clipped to "
        f"`v_max = {config.agents.v_max}`; forward Euler with `dt = {config.agents.dt}`.",
        "",
        "Reward, per agent and step: `w_error * error + w_progress * progress + w_collision * collision` "
        "(each term is in `infos`; {py:mod}`swarm_env.rewards`), with this scenario's settings "
        f"{weights}.",
        "",
        "## Parameters",
        "",
        "Every field of every part is a flat keyword of `make_config`, `parallel_env` and "
        "`vector_env`. *Here* is this scenario's value, *default* the part's own default, *rule* "
        "what `param` checks (`-`: the part checks it itself).",
        "",
        "| keyword | here | default | rule | part |",
        "| --- | --- | --- | --- | --- |",
    ]
    for slot, part in parts.items():
        kind = getattr(part, "kind", "") or part.family
        for f in dataclasses.fields(part):
            if not f.init:
                continue
            if f.default is not dataclasses.MISSING:
                default = _value(f.default)
            elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
                default = _value(f.default_factory())  # type: ignore[misc]
            else:
                default = "(required)"
            rule = f.metadata.get("rule") or "-"
            lines.append(
                f"| `{f.name}` | {_value(getattr(part, f.name))} | {default} | `{rule}` | {slot} `{kind}` "
                f"({{py:class}}`~{type(part).__module__}.{type(part).__qualname__}`) |"
            )
    kinds = _slot_kinds(config)
    lines += ["", "## Kinds each slot accepts", ""]
    if kinds:
        lines += [
            "What {py:func}`swarm_env.compat.accepted_kinds` says of this scenario: a kind the slot's "
            "selector keyword can swap in, or why it is refused.",
            "",
            "| slot | kind | accepted |",
            "| --- | --- | --- |",
        ]
        for slot, options in kinds.items():
            for kind, refusal in options.items():
                lines.append(f"| `{slot}` | `{kind}` | {'yes' if refusal is None else 'no: ' + _md(refusal)} |")
    else:
        lines += [
            "Not yet checked here (the compatibility table, `swarm_env.compat.accepted_kinds`, is not in "
            "this version). The kinds each family defines:",
            "",
            "| slot | selector keyword | kinds |",
            "| --- | --- | --- |",
        ]
        for slot, part in parts.items():
            family = part.family
            sel = f"`{part.selector}`" if part.selector else "(one kind)"
            lines.append(f"| `{slot}` | {sel} | " + ", ".join(f"`{k}`" for k in KINDS.get(family, {})) + " |")
    lines += [""] + baseline_section(name, results)
    lines += ["## Version history", ""]
    if history is not None:
        try:
            entries = list(history(name))
        except Exception as exc:
            logger.warning("swarm_env.versions.version_history(%s) failed: %s", name, exc)
            entries = []
        if entries:
            lines += ["| version | what changed |", "| --- | --- |"]
            lines += [f"| {v} | {_md(what)} |" for v, what in entries]
        else:
            lines.append("No recorded versions.")
    else:
        lines.append(
            "Not yet recorded (`swarm_env.versions` is not in this version). The environment ids are "
            f"`{env_id}` and `{central_id}`."
        )
    lines += [
        "",
        "## See also",
        "",
        f"- `make_config(\"{name}\").describe()` prints the same parts and values.",
        "- {doc}`../guides/adding` for what each part adds, and {doc}`index` for every scenario.",
        "",
    ]
    return "\n".join(lines)


def _picture_name(name: str) -> str:
    from swarm_env import make_config

    digest = hashlib.sha1(make_config(name).describe().encode()).hexdigest()[:10]
    return f"_images/{name}-{digest}.png"


def write_scenario_pages(app: Sphinx | None = None, directory: Path = SCENARIO_DIR, draw: bool = True) -> list[str]:
    """One page per registered scenario, and the index, into ``directory`` (the site's
    ``scenarios/``); a page of a scenario no longer registered is removed. ``draw=False`` leaves
    the pictures out (a test of the pages). Returns the scenarios' names."""
    from swarm_env.scenarios import describe, list_scenarios

    directory.mkdir(parents=True, exist_ok=True)
    names = list_scenarios()
    results = _results()
    paper = _paper_column()
    keep = set()
    for name in names:
        image = _picture_name(name)
        path = directory / image
        if draw and not path.exists():
            render_picture(name, path)
        keep.add(path.name)
        _write(directory / f"{name}.md", scenario_page(name, image, results, paper))
        keep.add(f"{name}.md")
    for stale in list(directory.glob("*.md")) + list((directory / "_images").glob("*.png")):
        if stale.name not in keep and stale.name != "index.md":
            stale.unlink()
    index = [
        "# Scenarios",
        "",
        "Every registered scenario (`swarm-env scenarios` lists the same), each with its own page "
        "generated from the registry when the site is built: a new `@register_scenario` function "
        "gets its page with no hand edit ({doc}`../guides/adding`).",
        "",
        "| scenario | what | paper |",
        "| --- | --- | --- |",
    ]
    for name in names:
        index.append(f"| [{name}]({name}.md) | {_md(describe(name))} | {_md(paper.get(name, ''))} |")
    index += ["", "```{toctree}", ":hidden:", ""] + names + ["```", ""]
    _write(directory / "index.md", "\n".join(index))
    return names


def _write(path: Path, text: str) -> None:
    """Write only on change, so an unchanged page is not rebuilt."""
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


# ----------------------------------------------------------------------------- architecture
def draw_architecture(path: Path) -> None:
    """The data flow (scenario, world, stages, adapters) and the layers, as an SVG."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    fig, ax = plt.subplots(figsize=(10, 6.2))
    ax.set_xlim(0, 100)
    ax.set_ylim(0, 62)
    ax.axis("off")
    boxes = {}

    def box(key, x, y, w, h, title, body, colour):
        ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.4", fc=colour, ec="#333", lw=1))
        ax.text(x + w / 2, y + h - 1.6, title, ha="center", va="top", fontsize=9.5, weight="bold")
        ax.text(x + w / 2, y + h - 4.6, body, ha="center", va="top", fontsize=7.5, linespacing=1.35)
        boxes[key] = (x, y, w, h)

    def arrow(a, b, label="", side="right"):
        (xa, ya, wa, ha), (xb, yb, wb, hb) = boxes[a], boxes[b]
        if side == "right":
            start, end = (xa + wa + 0.5, ya + ha / 2), (xb - 0.5, yb + hb / 2)
        else:
            start, end = (xa + wa / 2, ya - 0.5), (xb + wb / 2, yb + hb + 0.5)
        ax.add_patch(FancyArrowPatch(start, end, arrowstyle="-|>", mutation_scale=12, lw=1.1, color="#333"))
        if label:
            ax.text((start[0] + end[0]) / 2, (start[1] + end[1]) / 2 + 1.0, label, ha="center", fontsize=7, style="italic")

    box("parts", 1, 38, 20, 21, "parts", "agents, field, target,\nstart, topology, sensing,\nfaults, reward, observation\n(swarm_env.parts,\nswarm_env.targets)", "#e8f0fe")
    box("scenario", 27, 41, 18, 15, "Scenario", "one part per slot,\nflat keywords routed\nmake_config(name, **kw)\n(swarm_env.scenario)", "#e8f0fe")
    box("world", 51, 38, 22, 21, "World", "batched state (E, N, dim)\nreset / step / metrics\nfused or staged schedule\n(swarm_env.world)", "#fef7e0")
    box("stages", 51, 15, 22, 18, "compiled stages", "Euler step, field + target,\nk-nearest, rewards,\nobservation fill\n(swarm_env.kernels)", "#fef7e0")
    box("adapters", 79, 30, 20, 29, "adapters", "PettingZoo parallel / AEC\n(boundary_v1)\nGymnasium central view\nSB3 VecEnv (vector)\nTorchRL EnvBase\n(torchrl_batched)\nRLlib, BenchMARL (agents)", "#e6f4ea")
    box("policies", 79, 3, 20, 22, "policies", "the paper's laws\n(baselines)\nlearned: SB3, RLlib,\nBenchMARL (agents)\nact_batch(obs) -> v", "#fce8e6")
    box("episodes", 27, 15, 18, 16, "episode loop", "run_episodes, evaluation,\nreproduction, benchmark\n(swarm_env.episodes,\nagents, baselines)", "#fce8e6")
    arrow("parts", "scenario", "composed")
    arrow("scenario", "world", "built")
    arrow("world", "adapters", "observations")
    arrow("world", "stages", "one step", side="down")
    ax.add_patch(FancyArrowPatch((89, 29.5), (89, 25.5), arrowstyle="<|-|>", mutation_scale=12, lw=1.1, color="#333"))
    ax.text(90, 27.3, "obs / actions", fontsize=7, style="italic")
    ax.add_patch(FancyArrowPatch((45.5, 23), (50.5, 23), arrowstyle="<|-|>", mutation_scale=12, lw=1.1, color="#333"))
    ax.add_patch(FancyArrowPatch((78.5, 14), (45.5, 20), arrowstyle="-|>", mutation_scale=12, lw=1.1, color="#333", connectionstyle="arc3,rad=-0.15"))
    ax.text(60, 9.5, "act_batch", fontsize=7, style="italic")
    ax.text(1, 8, "layers, bottom up:\nswarm_env (world, parts, kernels, adapters)\n< baselines < agents < swarm_cli\neach imports only those below it", fontsize=7.5, va="center", linespacing=1.4)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)


def leaderboard_fragment(docs: Path = DOCS) -> str:
    """The benchmark guide's section on its results: a toctree of the benchmark's pages present
    under ``docs/benchmark`` and the figures none of them shows, or "not yet measured"."""
    pages = benchmark_pages(docs)
    if not pages:
        return textwrap.dedent(
            """\
            Not yet measured in this checkout: `swarm-env benchmark --out docs/benchmark` writes the
            leaderboard and the report there (and `--calibrate`, the calibration), and the next build
            of the site shows them here.
            """
        )
    titles = {"benchmark/leaderboard": "the leaderboard", "benchmark/report": "the report (every task's table)",
              "benchmark/calibration": "the calibration of the episode counts"}
    text = "The pages `swarm-env benchmark` wrote into `docs/benchmark/`, as it wrote them: " + ", ".join(
        titles[p] for p in pages) + ".\n\n```{toctree}\n:maxdepth: 1\n\n" + "\n".join(f"../{p}" for p in pages) + "\n```\n"
    shown = " ".join((docs / f"{p}.md").read_text() for p in pages)
    for figure, caption in BENCHMARK_FIGURES:
        if (docs / "benchmark" / figure).is_file() and figure not in shown:
            text += f"\n:::{{figure}} ../benchmark/{figure}\n:alt: {caption}\n\n`{figure}`: {caption}.\n:::\n"
    return text


def write_leaderboard_fragment() -> None:
    _write(DOCS / "guides" / "_leaderboard.md", leaderboard_fragment())


_LINK = re.compile(r"(!?)\[([^\]\n]*)\]\(([^)\s]+)\)")


def benchmark_links(text: str, page: Path, docs: Path, documents: set[str] | frozenset[str]) -> str:
    """The Markdown links and images of a page ``swarm-env benchmark`` wrote (``page``, under
    ``docs``) made safe for the nitpicky build: a link to a page of the site (``documents``: its
    docnames) or to a URL stays; to another file under ``docs`` that is there (``results.json``),
    a download; to anything else, its text. An image that is not there becomes its alt text."""

    def fix(m: re.Match) -> str:
        bang, label, target = m.groups()
        if re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:|#", target):
            return m.group(0)
        path = target.split("#", 1)[0]
        full = (page.parent / path).resolve()
        inside = full == docs.resolve() or docs.resolve() in full.parents
        if bang:
            return m.group(0) if inside and full.is_file() else f"*{label or path}*"
        if inside and full.suffix == ".md" and full.relative_to(docs.resolve()).with_suffix("").as_posix() in documents:
            return m.group(0)
        if inside and full.is_file() and full.suffix != ".md":
            return f"{{download}}`{label or path} <{path}>`"
        return label or path

    return _LINK.sub(fix, text)


def source_read(app: Sphinx, docname: str, source: list[str]) -> None:
    if docname.startswith("benchmark/"):
        source[0] = benchmark_links(source[0], DOCS / f"{docname}.md", DOCS, app.env.found_docs)


# ----------------------------------------------------------------------------- API reference
#: the public surface, section by section: (title, intro, modules)
API_SECTIONS: list[tuple[str, str, list[str]]] = [
    ("The package", "What `import swarm_env` gives.", ["swarm_env"]),
    (
        "Scenarios and parts",
        "A scenario composes one part per slot; the targets, fields and flows are the parts the world asks most of.",
        [
            "swarm_env.scenario",
            "swarm_env.scenarios",
            "swarm_env.parts",
            "swarm_env.parts.base",
            "swarm_env.parts.agents",
            "swarm_env.parts.field",
            "swarm_env.parts.start",
            "swarm_env.parts.topology",
            "swarm_env.parts.sensed",
            "swarm_env.parts.sensing",
            "swarm_env.parts.faults",
            "swarm_env.parts.reward",
            "swarm_env.parts.observation",
            "swarm_env.parts.carried",
            "swarm_env.compat",
            "swarm_env.versions",
            "swarm_env.targets",
            "swarm_env.fields",
            "swarm_env.flows",
            "swarm_env.puffs",
            "swarm_env.config",
            "swarm_env.topology",
            "swarm_env.frames",
            "swarm_env.shield",
            "swarm_env.scenarios.paper",
            "swarm_env.scenarios.faults",
            "swarm_env.scenarios.training",
            "swarm_env.scenarios.deforming",
            "swarm_env.scenarios.ellipse",
            "swarm_env.scenarios.flows",
            "swarm_env.scenarios.split_merge",
        ],
    ),
    (
        "The world and its adapters",
        "The batched world, and the interfaces of each framework over it.",
        [
            "swarm_env.world",
            "swarm_env.boundary_v1",
            "swarm_env.central",
            "swarm_env.vector",
            "swarm_env.torchrl_batched",
            "swarm_env.observations",
            "swarm_env.rewards",
            "swarm_env.faults",
            "swarm_env.episodes",
            "swarm_env.components",
            "swarm_env.render",
            "swarm_env.kernels",
            "swarm_env.kernels.step",
            "swarm_env.kernels.neighbours",
        ],
    ),
    ("Baselines", "The paper's laws as policies on the env's observations.", ["baselines", "baselines.policies", "baselines.laws", "baselines.reproduce"]),
    ("Benchmarks", "Speed and fault measurements.", ["benchmarks.faults"]),
    (
        "Training and evaluation",
        "The registry of backends and what they share.",
        [
            "agents",
            "agents.backends",
            "agents.metrics",
            "agents.runs",
            "agents.train",
            "agents.evaluate",
            "agents.policies",
            "agents.shield",
            "agents.encoders",
            "agents.rllib_env",
            "agents.rllib_train",
            "agents.benchmarl_tasks",
            "agents.benchmarl_train",
            "agents.fault_mix",
            "agents.mix_env",
            "agents.world_mix",
            "agents.closing",
            "agents.warm_start",
            "agents.anchored",
            "agents.imitation",
            "agents.recipes",
            "agents.pilots",
            "agents.pretrained",
        ],
    ),
    (
        "Diagnostics of the learned policies",
        "What the generalist guide's measurements ran: where the mean error comes from, the spacing on the boundary, "
        "the steering across it.",
        ["agents.approach", "agents.spacing", "agents.normal_control"],
    ),
]


def _exists(module: str) -> bool:
    import importlib.util

    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def api_modules() -> list[str]:
    return [m for _, _, mods in API_SECTIONS for m in mods if _exists(m)]


def write_api_pages(app: Sphinx) -> None:
    from sphinx.ext.autodoc.mock import mock

    api = DOCS / "api"
    api.mkdir(exist_ok=True)
    keep = {"index.md"}
    index = [
        "# API reference",
        "",
        "Built by autodoc from the docstrings, which are the manuals of each module. A public "
        "function, class or method without a docstring fails the build.",
        "",
    ]
    documented = set(api_modules())
    for title, intro, modules in API_SECTIONS:
        present = [m for m in modules if _exists(m)]
        if not present:
            continue
        index += [f"## {title}", "", intro, "", "```{eval-rst}", ".. autosummary::", ""]
        index += [f"   {m}" for m in present]
        index += ["```", ""]
        for module in present:
            keep.add(f"{module}.md")
            page = [f"# `{module}`", "", "```{eval-rst}", f".. automodule:: {module}"]
            with mock(app.config.autodoc_mock_imports):
                mod = importlib.import_module(module)
            if hasattr(mod, "__path__"):
                # a package: its own objects here, what it re-exports linked to where it is defined
                own = [n for n, o in vars(mod).items() if getattr(o, "__module__", None) == module and not n.startswith("_") and callable(o)]
                page += ["   :no-members:", ""]
                for name in own:
                    kind = "autoclass" if isinstance(getattr(mod, name), type) else "autofunction"
                    page += [f".. {kind}:: {module}.{name}", "   :members:" if kind == "autoclass" else "", ""]
                exported = [n for n in getattr(mod, "__all__", []) if n not in own]
                rows = []
                for name in exported:
                    obj = getattr(mod, name, None)
                    home = getattr(obj, "__module__", None)
                    if home and home in documented and hasattr(obj, "__qualname__"):
                        rows.append(f"   {home}.{obj.__qualname__}")
                if rows:
                    page += ["Re-exported here:", ""] + [f"- :py:obj:`~{r.strip()}`" for r in rows]
            else:
                page += ["   :members:", "   :undoc-members:"]
            page += ["```", ""]
            _write(api / f"{module}.md", "\n".join(page))
    index += ["```{toctree}", ":hidden:", ""] + api_modules() + ["```", ""]
    _write(api / "index.md", "\n".join(index))
    for stale in api.glob("*.md"):
        if stale.name not in keep:
            stale.unlink()


def builder_inited(app: Sphinx) -> None:
    if not app.config.swarm_docs_generate:
        return
    write_api_pages(app)
    write_scenario_pages(app)
    svg = GENERATED / "architecture.svg"
    draw_architecture(svg)
    write_leaderboard_fragment()


def setup(app: Sphinx) -> dict[str, Any]:
    app.connect("builder-inited", builder_inited)
    app.connect("autodoc-process-docstring", process_docstring)
    app.connect("autodoc-skip-member", skip_member)
    app.connect("missing-reference", resolve_short_name)
    app.connect("source-read", source_read)
    # napoleon's settings, for its docstring processing called from process_docstring
    from sphinx.ext.napoleon import Config

    for option, default, rebuild, *_ in Config._config_values:
        if option not in app.config.values:
            app.add_config_value(option, default, rebuild)
    #: public objects that have no docstring today (reported, not hidden: a new one fails the build)
    app.add_config_value("swarm_docs_undocumented", frozenset(), "env")
    #: write the generated pages at the start of the build (off: a small build of a test)
    app.add_config_value("swarm_docs_generate", True, "env")
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
