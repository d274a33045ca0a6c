"""The training backends behind one interface, and policies by name.

| backend | policy prefixes | module | extra |
| --- | --- | --- | --- |
| ``sb3`` | ``ppo:DIR``, ``sac:DIR`` | :mod:`agents.train` | (core) |
| ``rllib`` | ``rllib:DIR`` | :mod:`agents.rllib_train` | ``rllib`` |
| ``benchmarl`` | ``benchmarl:DIR`` | :mod:`agents.benchmarl_train` | ``benchmarl`` |

Each :class:`Backend` has ``train(config, out) -> run dir`` (``config`` from its module's
``build_config``), ``load(run_dir, world) -> policy`` (with ``act_batch``) and ``main(argv)`` (its
``swarm-env train --backend NAME`` command line). The backend's module, and with it its
framework, is imported only when one of these is called. Every backend builds its ``config.json``
from :func:`agents.runs.common_config`, evaluates on held-out seeds with
:func:`agents.runs.evaluate_held_out` and keeps a best checkpoint by :func:`agents.runs.is_better`
where it keeps one (SB3; RLlib and BenchMARL keep their final checkpoint).

| spec (:func:`make_any_policy`) | policy |
| --- | --- |
| ``snake``, ``snake-faithful``, ``gradient-tangent``, ... | ``baselines.make_policy(name, world)`` |
| ``random`` | :class:`baselines.RandomPolicy` (uniform velocities in ``[-v_max, v_max]``, seeded with ``seed``) |
| ``ppo:DIR``, ``sac:DIR`` | the model trained into ``DIR`` by :func:`agents.train.train` (its best checkpoint if any, else the last; a ``recurrent_ppo`` run loads as ``ppo:DIR``) |
| ``ppo:DIR@last``, ``sac:DIR@last`` | that run's final model (``DIR/last``), the one a recipe ships (:func:`agents.recipes.ship`) |
| ``rllib:DIR`` | the RLlib PPO run in ``DIR`` of :func:`agents.rllib_train.train_rllib` (its final checkpoint; the ``rllib`` extra) |
| ``benchmarl:DIR`` | the BenchMARL run in ``DIR`` of :func:`agents.benchmarl_train.train_benchmarl` (its final checkpoint; the ``benchmarl`` extra) |
| ``pretrained:NAME`` | a policy shipped in the package (:mod:`agents.pretrained`; ``swarm-env pretrained`` lists them), loaded like ``ppo:DIR`` |
| ``<spec>+shield`` | ``<spec>`` behind the separation shield of :mod:`agents.shield` (margin 2, or the margin a ``ppo:DIR`` run was trained behind, ``swarm-env train --shield``) |
"""

from __future__ import annotations

import argparse
import importlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any


@dataclass(frozen=True)
class Backend:
    """A training backend: its name, its policy-spec prefixes and the module that implements it
    (``build_config``, ``run(config, out, **options) -> final evaluation``, ``load(run_dir,
    world)``, ``main(argv)``), imported on first use."""

    name: str
    prefixes: tuple[str, ...]
    module: str
    extra: str | None = None

    def implementation(self) -> ModuleType:
        """The backend's module (imports its framework's light parts only; the heavy ones load
        when it trains or loads)."""
        return importlib.import_module(self.module)

    def train(self, config: Mapping[str, Any], out: str | Path | None = None, **options: Any) -> Path:
        """Train the run ``config`` (of the module's ``build_config``) into ``out`` (default
        ``runs/<name>``); returns the run directory. ``options`` are the module's ``run``
        options that are not part of the run (threads, progress output, a Ray address, ...)."""
        out = Path(f"runs/{self.name}" if out is None else out)
        self.implementation().run(dict(config), out, **options)
        return out

    def load(self, run_dir: str | Path, world: Any = None) -> Any:
        """The policy trained into ``run_dir``, for ``world`` (a :class:`~swarm_env.world.World`)."""
        return self.implementation().load(run_dir, world)

    def main(self, argv: Sequence[str]) -> int:
        """``swarm-env train --backend <name> ...`` (without the ``--backend``)."""
        return int(self.implementation().main(list(argv)) or 0)


BACKENDS: dict[str, Backend] = {
    b.name: b
    for b in (
        Backend("sb3", ("ppo", "sac"), "agents.train"),
        Backend("rllib", ("rllib",), "agents.rllib_train", "rllib"),
        Backend("benchmarl", ("benchmarl",), "agents.benchmarl_train", "benchmarl"),
    )
}
#: policy-spec prefix (``prefix:DIR``) -> backend
PREFIXES: dict[str, Backend] = {p: b for b in BACKENDS.values() for p in b.prefixes}


def backend(name: str) -> Backend:
    """The backend called ``name`` (``sb3``, ``rllib``, ``benchmarl``)."""
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; expected one of: {', '.join(BACKENDS)}")
    return BACKENDS[name]


SHIELD_SUFFIX = "+shield"


def _resolved(spec: str) -> str:
    """``pretrained:NAME`` as the ``ppo:DIR`` of its package folder; any other spec unchanged."""
    prefix, _, rest = spec.partition(":")
    if prefix == "pretrained":
        from agents import pretrained

        return f"ppo:{pretrained.directory(rest)}"
    return spec


def _trained_margin(spec: str) -> float:
    """The shield margin the run named by ``spec`` was trained behind (its ``env_kwargs``), else 2."""
    from agents.runs import LAST_SUFFIX

    prefix, _, rest = _resolved(spec).partition(":")
    rest = rest.removesuffix(LAST_SUFFIX)
    if prefix in ("ppo", "sac") and rest and (Path(rest) / "config.json").is_file():
        from agents.runs import run_config

        margin = run_config(rest).get("env_kwargs", {}).get("shield")
        if margin is not None:
            return float(margin)
    return 2.0


def make_any_policy(spec: str, world: Any, seed: int = 0) -> Any:
    """The policy named by ``spec`` (see the module table) for a :class:`~swarm_env.world.World`;
    a spec ending in ``+shield`` is that policy behind :class:`agents.shield.SeparationShield`."""
    if spec.endswith(SHIELD_SUFFIX):
        from agents.shield import shielded

        base = spec[: -len(SHIELD_SUFFIX)]
        return shielded(make_any_policy(base, world, seed), world, _trained_margin(base))
    prefix, _, rest = _resolved(spec).partition(":")
    if prefix in PREFIXES and rest:
        return PREFIXES[prefix].load(rest, world)
    from baselines import make_policy

    return make_policy(spec, world, **({"seed": seed} if spec == "random" else {}))


def policy_spec_problem(spec: str) -> str | None:
    """Why ``spec`` (see :func:`make_any_policy`) cannot name a policy, or None; checks names and
    that a run directory holds a ``config.json``, without loading anything."""
    if spec.endswith(SHIELD_SUFFIX):
        return policy_spec_problem(spec[: -len(SHIELD_SUFFIX)])
    prefix, sep, rest = spec.partition(":")
    if prefix == "pretrained":
        from agents import pretrained

        if rest not in pretrained.names():
            return f"{spec!r}: unknown pretrained policy {rest!r}; expected one of: {', '.join(pretrained.names())}"
        return None
    if sep and prefix in PREFIXES:
        from agents.runs import LAST_SUFFIX

        last = rest.endswith(LAST_SUFFIX)
        rest = rest.removesuffix(LAST_SUFFIX)
        if last and PREFIXES[prefix].name != "sb3":
            return f"{spec!r}: {LAST_SUFFIX} is for SB3 runs (ppo:DIR, sac:DIR); a {prefix} run keeps its final checkpoint only"
        if not rest:
            return f"{spec!r} needs a run directory after the colon, e.g. {prefix}:runs/{prefix}"
        if not (Path(rest) / "config.json").is_file():
            return f"{spec!r}: no config.json in {rest!r} (is it a training output directory?)"
        if last and not (Path(rest) / "last" / "policy.json").is_file():
            return f"{spec!r}: no final model (last/policy.json) in {rest!r}: has the run finished?"
        return None
    from baselines import POLICY_NAMES

    if spec not in POLICY_NAMES:
        learned = ", ".join([*(f"{p}:DIR" for p in PREFIXES), "pretrained:NAME"])
        return f"unknown policy {spec!r}; expected one of: {', '.join(POLICY_NAMES)}, {learned}"
    return None


def train_main(argv: Sequence[str] | None = None) -> int:
    """``swarm-env train [--backend NAME] ...``: the rest of the command line goes to the backend's
    own ``main`` (``sb3`` by default)."""
    import sys

    argv = list(sys.argv[1:] if argv is None else argv)
    pre = argparse.ArgumentParser(prog="swarm-env train", add_help=False)
    pre.add_argument("--backend", choices=list(BACKENDS), default="sb3")
    known, rest = pre.parse_known_args(argv)
    return backend(known.backend).main(rest)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(train_main())
