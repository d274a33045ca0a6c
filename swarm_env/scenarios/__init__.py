"""Named scenarios: the paper's experiments, their fault variants, and tasks past the paper.

A scenario is a function returning a :class:`~swarm_env.scenario.Scenario` composed of parts;
its docstring cites its place in the paper. :func:`register_scenario` adds one (the modules of
this package register theirs on import, and any new module placed here is imported too: a new
scenario is one new file). ``make_config(name, **overrides)`` builds one with any flat keyword
overridden (an unknown scenario or keyword is an error listing the valid ones).

| scenario | module | paper | agents | law it pairs with |
| --- | --- | --- | --- | --- |
| ``paper_2d_single`` | ``paper`` | Sec. II, eq. (1), Figs. 1-2 | 1 | gradient-tangent |
| ``paper_2d_sparsing`` | ``paper`` | Sec. II, eq. (4), Fig. 4 | 4 | gradient-tangent + sparsing |
| ``paper_2d_expanding`` | ``paper`` | Sec. II, Fig. 3 | 3 | gradient-tangent |
| ``paper_2d_swarm`` | ``paper`` | Sec. IV, eq. (eqdisc2), Figs. 5-7 | 25 | snake |
| ``paper_2d_time_varying`` | ``paper`` | Sec. IV, Figs. 8-9 | 25 | snake |
| ``paper_3d_surface`` | ``paper`` | Sec. V, eq. (ELtemp) | 5 x 25 grid | surface snake |
| ``paper_3d_curve`` | ``paper`` | Sec. V, eq. (exquisite), Figs. 10-11 | 14 | snake (3D ring) |
| ``paper_3d_time_varying`` | ``paper`` | Sec. V, eq. (initsp), Fig. 12 | 5 x 25 grid | surface snake |
| ``paper_3d_deforming`` | ``deforming`` | Sec. V, eq. (initsp): "the sphere undergoes slight deformations" | 5 x 25 grid | surface snake |
| ``paper_2d_swarm_noisy`` | ``faults`` | Sec. IV with sensor noise | 25 | snake |
| ``paper_2d_swarm_failures`` | ``faults`` | Sec. IV, 5 agents fail at t = 3 | 25 | snake |
| ``paper_2d_swarm_lossy`` | ``faults`` | Sec. IV, 30% message loss | 25 | snake |
| ``paper_2d_swarm_lag`` | ``faults`` | Sec. IV, actuator lag 0.05 | 25 | snake |
| ``random_field_2d`` | ``training`` | not in the paper | 25 | any |
| ``ellipse_2d`` | ``ellipse`` | not in the paper: the walk-through of ``docs/guides/adding.md`` | 25 | snake |
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable

from swarm_env.checks import is_int
from swarm_env.scenario import Scenario

_SCENARIOS: dict[str, Callable[[], Scenario]] = {}


def register_scenario(fn: Callable[[], Scenario]) -> Callable[[], Scenario]:
    """Register ``fn`` (no arguments, returns a :class:`Scenario`) under its name; a decorator."""
    if fn.__name__ in _SCENARIOS and _SCENARIOS[fn.__name__] is not fn:
        raise ValueError(f"a scenario named {fn.__name__!r} is already registered")
    _SCENARIOS[fn.__name__] = fn
    return fn


def list_scenarios() -> list[str]:
    """The names of every scenario."""
    return list(_SCENARIOS)


def describe(name: str) -> str:
    """The first paragraph of a scenario's docstring, on one line."""
    return " ".join((_lookup(name).__doc__ or "").strip().split("\n\n")[0].split())


def _lookup(name: str) -> Callable[[], Scenario]:
    if name not in _SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; valid scenarios: {', '.join(_SCENARIOS)}")
    return _SCENARIOS[name]


def make_config(scenario: str | Scenario = "paper_2d_swarm", **overrides) -> Scenario:
    """The scenario ``scenario`` (a name, or a ready :class:`Scenario`) with ``overrides`` applied
    and validated. Changing ``n_agents`` of a grid scenario needs a matching ``grid_shape``; of a
    ``points`` start, it keeps the first ``n_agents`` points."""
    config = scenario.replace() if isinstance(scenario, Scenario) else _lookup(scenario)()
    if "n_agents" in overrides and config.start.kind == "points" and "start_points" not in overrides:
        n = overrides["n_agents"]
        # only a valid count trims the points; anything else is named by validate() below
        if is_int(n) and 1 <= n <= len(config.start_points):
            overrides["start_points"] = config.start_points[:n]
    config = config.replace(**overrides)
    config.validate()
    return config


# the built-in scenarios, in the order they are listed; then any other module of this package
for _module in ("paper", "faults", "training"):
    importlib.import_module(f"{__name__}.{_module}")
for _info in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_info.name}")
