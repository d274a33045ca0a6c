"""The cost of the training-only closing-speed term (:mod:`agents.closing`) on the training env
of the ``generalist_2d_base`` recipe (the from-scratch run): ``python -m benchmarks.closing_step [--rounds 10] [--steps 50]``.

Steps the recipe's mixture (six world slots, 235 agents) bare and wrapped by
:class:`agents.closing.ClosingPenalty`, the two built alike and timed in alternation, ``steps``
random-action steps a round; prints the median wall time per step of each and their ratio (a
ratio measured in one run, so a shared machine's load falls on both). The figure is in
``benchmarks/README.md``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from swarm_env.argtypes import positive_int


def measure(rounds: int = 10, steps: int = 50, weight: float = 0.3) -> dict[str, float]:
    """Median seconds per step, bare and with the term, and their ratio."""
    from agents.closing import ClosingPenalty
    from agents.recipes import RECIPES
    from agents.runs import DEFAULT_WORLD_OVERRIDES
    from agents.world_mix import WorldMixVecEnv

    r = RECIPES["generalist_2d_base"]
    kwargs = {"env_kwargs": r["env_kwargs"], "overrides": {**DEFAULT_WORLD_OVERRIDES, **r["overrides"]}}
    envs = {"bare": WorldMixVecEnv(r["train_mix"], seed=0, **kwargs),
            "closing": ClosingPenalty(WorldMixVecEnv(r["train_mix"], seed=0, **kwargs), weight)}
    rng = np.random.default_rng(0)
    times: dict[str, list[float]] = {name: [] for name in envs}
    for env in envs.values():
        env.reset()
    for _ in range(rounds):
        for name, env in envs.items():
            start = time.perf_counter()
            for _ in range(steps):
                env.step(rng.uniform(-1, 1, (env.num_envs, 2)).astype(np.float32))
            times[name].append((time.perf_counter() - start) / steps)
    bare, closing = float(np.median(times["bare"])), float(np.median(times["closing"]))
    return {"bare_s": bare, "closing_s": closing, "ratio": closing / bare}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=positive_int, default=10)
    p.add_argument("--steps", type=positive_int, default=50)
    args = p.parse_args(argv)
    m = measure(args.rounds, args.steps)
    print(f"median step: bare {m['bare_s'] * 1e3:.2f} ms, with the term {m['closing_s'] * 1e3:.2f} ms, "
          f"ratio {m['ratio']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
