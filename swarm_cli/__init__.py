"""The ``swarm-env`` command.

| subcommand | does |
| --- | --- |
| ``swarm-env scenarios`` | list the scenarios, one line each |
| ``swarm-env demo`` | run a policy on a scenario; write a PNG and an animated GIF; print the metrics |
| ``swarm-env reproduce --out DIR`` | reproduce the paper's figures and claims (``baselines.reproduce``) |
| ``swarm-env beyond --out DIR`` | the worlds past the paper: table and figures (``baselines.beyond``) |
| ``swarm-env train ...`` | train an RL policy with a backend of the registry (``agents.backends``) |
| ``swarm-env eval ...`` | compare policies on the same seeds (``agents.evaluate``) |
| ``swarm-env benchmark ...`` | the benchmark suites with confidence intervals (``agents.benchmark``) |
| ``swarm-env pretrained`` | list the pretrained policies shipped in the package (``agents.pretrained``) |
| ``swarm-env convert-policy ...`` | turn an SB3 run (zip + pkl: pickle, trusted files only) into weights + JSON (``agents.safe_policy``) |
| ``swarm-env bench ...`` | speed against peers (``benchmarks/bench.py``) |

Bad flags exit like argparse (code 2, the flag named) before any work: the argparse types of
:mod:`swarm_env.argtypes` are shared by every subcommand's parser.

This package sits above everything it dispatches to (:mod:`swarm_env`, :mod:`baselines`,
:mod:`agents`, :mod:`benchmarks`): nothing below imports it. ``python -m swarm_cli`` runs it too.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import numpy as np

from swarm_env.argtypes import non_negative_int, positive_int
from swarm_env.scenarios import describe, list_scenarios, make_config

SIMPLE_POLICIES = ("zero",)


def image_formats() -> list[str]:
    """File extensions ``savefig`` can write (without the dot)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def _check_demo(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """``demo``'s ``--out`` and ``--policy``, before anything runs."""
    out = Path(args.out)
    suffix = out.suffix.lower().lstrip(".")
    if out.is_dir():
        parser.error(f"argument --out: expected an image file path, got the directory {args.out!r}")
    if suffix == "gif":
        parser.error(f"argument --out: the GIF is written beside the image as <name>.gif; give an image path such as {out.with_suffix('.png')}")
    if suffix and suffix not in image_formats():
        parser.error(f"argument --out: unsupported image format {out.suffix!r}; expected one of: {', '.join(image_formats())}")
    if out.parent.exists() and not out.parent.is_dir():
        parser.error(f"argument --out: {out.parent} is not a directory")
    from baselines import POLICY_NAMES

    names = list(dict.fromkeys((*SIMPLE_POLICIES, *POLICY_NAMES)))
    if args.policy not in names:
        parser.error(f"argument --policy: unknown policy {args.policy!r}; expected one of: {', '.join(names)}")


def _scenarios(_: argparse.Namespace) -> int:
    width = max(map(len, list_scenarios()))
    for name in list_scenarios():
        print(f"{name:<{width}}  {describe(name)}")
    return 0


class _ZeroPolicy:
    """Every agent stands still (the ``zero`` demo policy)."""

    def __init__(self, dim: int) -> None:
        self.dim = dim

    def act_batch(self, obs: np.ndarray) -> np.ndarray:
        return np.zeros(obs.shape[:-1] + (self.dim,))


def _policy_for(name: str, world, seed: int):
    """The policy ``name`` (``zero``, or a :data:`baselines.POLICY_NAMES` name; ``random`` seeded
    with ``seed``) for ``world``."""
    if name == "zero":
        return _ZeroPolicy(world.dim)
    from baselines import make_policy

    return make_policy(name, world, **({"seed": seed} if name == "random" else {}))


def _demo(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from swarm_env.episodes import run_episodes
    from swarm_env.render import Renderer, save_gif
    from swarm_env.world import World

    config = make_config(args.scenario, **({"max_cycles": args.steps} if args.steps else {}))
    world = World(config, num_envs=1)
    try:
        policy = _policy_for(args.policy, world, args.seed)
    except (ValueError, TypeError) as exc:  # e.g. a law that does not fit the scenario
        args.parser.error(f"argument --policy: {exc}")
    renderer = Renderer(world)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    frames: list[np.ndarray] = []
    every = max(1, config.max_cycles // args.frames)
    bar = tqdm(total=config.max_cycles, desc=f"{args.policy} on {args.scenario}", unit="step")

    def frame(_result, _was_alive) -> None:
        step = bar.n
        bar.update()
        if step % every == 0 or step == config.max_cycles - 1:
            import matplotlib.pyplot as plt  # after the renderer has chosen the backend

            ax = renderer.draw()
            frames.append(renderer.to_rgb(ax))
            plt.close(ax.figure)

    with bar:
        run = run_episodes(world, policy, seed=args.seed, on_step=frame)
    import matplotlib.pyplot as plt

    paths = run.positions[:, 0].swapaxes(0, 1)  # (N, T + 1, dim)
    ax = renderer.draw(trails=list(paths), title=f"{args.policy} on {args.scenario}, t = {world.t[0]:.2f}")
    ax.figure.savefig(out, dpi=100)
    plt.close(ax.figure)
    gif = out.with_suffix(".gif")
    save_gif(frames, str(gif))
    print(f"wrote {out} and {gif}")
    for key, value in run.metrics.items():
        print(f"  {key:>20}: {value[-1, 0]:.4g}")
    return 0


def _delegate(target: str, argv: list[str]) -> int:
    """Run ``module:function`` (default function ``main``) on ``argv``."""
    module, _, function = target.partition(":")
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        print(f"swarm-env: {module} is not available: {exc}", file=sys.stderr)
        return 2
    return int(getattr(mod, function or "main")(argv) or 0)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="swarm-env", description="Swarm boundary tracking (Triandaf & Schwartz).")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("scenarios", help="list the scenarios").set_defaults(func=_scenarios)
    demo = sub.add_parser("demo", help="run a policy and write a PNG and a GIF")
    demo.add_argument("--scenario", default="paper_2d_swarm", choices=list_scenarios())
    demo.add_argument("--policy", default="snake", help="zero, random, or a baselines name (snake, gradient-tangent, ...)")
    demo.add_argument("--out", default="demo/swarm.png", help="PNG path; the GIF is written beside it")
    demo.add_argument("--steps", type=non_negative_int, default=300, help="steps to run (0: the scenario's max_cycles)")
    demo.add_argument("--frames", type=positive_int, default=50, help="frames in the GIF")
    demo.add_argument("--seed", type=non_negative_int, default=0)
    demo.set_defaults(func=_demo, parser=demo)
    for name, module, text in (
        ("reproduce", "baselines.reproduce", "reproduce the paper's figures and claims"),
        ("beyond", "baselines.beyond", "the worlds past the paper: flows, splitting boundaries"),
        ("train", "agents.backends:train_main", "train an RL policy (--backend sb3, rllib or benchmarl)"),
        ("eval", "agents.evaluate", "evaluate policies on the same seeds"),
        ("benchmark", "agents.benchmark", "the benchmark suites, with confidence intervals"),
        ("pretrained", "agents.pretrained", "list the pretrained policies in the package"),
        ("convert-policy", "agents.safe_policy:convert_main", "convert an SB3 run to weights + JSON (runs pickle: trusted files only)"),
        ("bench", "benchmarks.bench", "speed against peers"),
    ):
        p = sub.add_parser(name, help=text, add_help=False)
        p.set_defaults(func=None, module=module)
    if argv and argv[0] in ("reproduce", "beyond", "train", "eval", "benchmark", "pretrained", "convert-policy", "bench"):
        ns = parser.parse_args(argv[:1])
        return _delegate(ns.module, argv[1:])
    args = parser.parse_args(argv)
    if args.command == "demo":
        _check_demo(args.parser, args)
    return int(args.func(args))


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
