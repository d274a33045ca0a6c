"""PPO throughput and the reference training run (long: not part of the tests).

``python -m benchmarks.train_ppo throughput`` measures end-to-end training speed, rollout and
update together, in agent-steps per second, of each training setup of :data:`VARIANTS` (the
MLP, the deepsets encoder, the centralised critic, random faults, the window and the LSTM) with the training defaults of
:mod:`agents.train` (8 worlds of 25 agents, 200 slots, ``n_steps = 64``, ``batch_size = 3200``,
``n_epochs = 5``, 64 x 64 heads; ``--hp`` changes one for all), and the MLP and deepsets on
the "wide" settings (32 worlds, ``n_steps = 16``, ``batch_size = 6400``), one after the other in
one process so that their ratios are comparable on a shared machine. It also times the env alone.

``python -m benchmarks.train_ppo train --out runs/ppo_paper`` runs the reference training of
:func:`agents.train.train` on ``paper_2d_swarm`` and then compares the best checkpoint with the
snake on held-out seeds (``agents.evaluate``), printing the table.
"""

from __future__ import annotations

import argparse
import json
import time

#: The training setups timed side by side by ``throughput`` (name: hyper-parameters, env
#: kwargs, fault kinds drawn per episode, worlds): the issue's MLP baseline first. ``None``
#: worlds: ``--num-envs``. The "wide" rows collect the same 12 800 agent-steps per update from
#: 32 worlds of 16 steps instead of 8 worlds of 64, and take 2 minibatches of 6 400 per epoch
#: instead of 4 of 3 200 (``docs/rl/README.md`` compares what the two settings learn).
WIDE = {"n_steps": 16, "batch_size": 6400}
VARIANTS: dict[str, tuple[dict, dict, list, int | None]] = {
    "mlp (gradient frame)": ({}, {"frame": "gradient"}, [], None),
    "mlp wide (gradient frame)": (WIDE, {"frame": "gradient"}, [], 32),
    "deepsets (gradient_log)": ({"encoder": "deepsets"}, {"frame": "gradient_log"}, [], None),
    "deepsets wide (gradient_log)": ({"encoder": "deepsets", **WIDE}, {"frame": "gradient_log"}, [], 32),
    "deepsets + central critic": ({"encoder": "deepsets", "critic": "central"}, {"frame": "gradient_log"}, [], None),
    "deepsets + random faults": ({"encoder": "deepsets"}, {"frame": "gradient_log"},
                                 ["clean", "noisy", "failures", "lossy", "lag"], None),
    # the two memories of docs/guides/generalist.md ("Recurrent PPO against the window")
    "deepsets + window (history 4)": ({"encoder": "deepsets"}, {"frame": "gradient_log", "history": 4}, [], None),
    "deepsets + LSTM (recurrent_ppo)": ({"encoder": "deepsets"}, {"frame": "gradient_log"}, [], None),
}
#: the variants trained by another algorithm than PPO (the ``recurrent`` extra's RecurrentPPO)
VARIANT_ALGOS = {"deepsets + LSTM (recurrent_ppo)": "recurrent_ppo"}


def throughput(steps: int, num_envs: int, threads: int, variants: list[str] | None = None,
               hyperparams: dict | None = None) -> dict[str, float]:
    """Agent-steps per second of PPO training (rollout and update: the path of
    :func:`agents.train.run`, with its ``VecMonitor`` + ``VecNormalize``) for each of
    :data:`VARIANTS` in this process, one after the other, and of the env alone."""
    import numpy as np

    import swarm_env
    from agents.runs import set_threads
    from agents.train import build_config, make_model, make_vec_env, normalised_env

    set_threads(threads)
    out: dict[str, float] = {}
    for name in variants or list(VARIANTS):
        hp, env_kwargs, faults, worlds = VARIANTS[name]
        config = build_config("paper_2d_swarm", VARIANT_ALGOS.get(name, "ppo"), steps, worlds or num_envs, 0, {}, {**hp, **(hyperparams or {})},
                              env_kwargs, 10**12, 1, 10**12, threads, train_faults=faults)
        venv = normalised_env(config, make_vec_env(config))
        model = make_model(config, venv, None)
        model.learn(config["hyperparams"]["n_steps"] * venv.num_envs)  # warm-up: one rollout and update
        start = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        out[name] = round(steps / (time.perf_counter() - start))
    env = swarm_env.vector_env("paper_2d_swarm", num_envs=num_envs, frame="gradient", start_jitter=0.05)
    env.reset()
    actions = np.random.default_rng(0).uniform(-0.2, 0.2, (env.num_envs, 2)).astype(np.float32)
    start = time.perf_counter()
    n = 500
    for _ in range(n):
        env.step(actions)
    out["env alone"] = round(n * env.num_envs / (time.perf_counter() - start))
    return out


def reference_training(out: str, total_steps: int, seed: int, scenario: str = "paper_2d_swarm") -> str:
    """Train with the defaults of :func:`agents.train.train` (gradient frame, action scale 8,
    training starts jittered by 0.2 in 300-step episodes) and compare the best checkpoint with
    the snake on 8 held-out episodes (seed 12345, start jitter 0.05)."""
    from agents.evaluate import evaluate
    from agents.train import train

    train(
        scenario,
        total_steps=total_steps,
        num_envs=8,
        seed=seed,
        out=out,
        progress_bar=False,
    )
    evaluate(
        scenario,
        ["snake", "snake-faithful", "gradient-tangent", "random", f"ppo:{out}"],
        episodes=8,
        seed=12345,
        out=f"{out}/comparison",
        start_jitter=0.05,
    )
    return open(f"{out}/comparison/results.md").read()


def main(argv: list[str] | None = None) -> int:
    from swarm_env.argtypes import non_negative_int, positive_int

    p = argparse.ArgumentParser(prog="python -m benchmarks.train_ppo")
    sub = p.add_subparsers(dest="mode", required=True)
    t = sub.add_parser("throughput")
    t.add_argument("--steps", type=positive_int, default=256_000)
    t.add_argument("--num-envs", type=positive_int, default=8)
    t.add_argument("--threads", type=positive_int, default=1)
    t.add_argument("--variants", default=None, help=f"comma-separated, from: {'; '.join(VARIANTS)} (default all)")
    t.add_argument("--hp", action="append", default=[], metavar="KEY=VALUE", help="a hyper-parameter for every variant")
    r = sub.add_parser("train")
    r.add_argument("--out", default="runs/ppo_paper")
    r.add_argument("--total-steps", type=positive_int, default=15_000_000)
    r.add_argument("--seed", type=non_negative_int, default=0)
    r.add_argument("--scenario", default="paper_2d_swarm")
    args = p.parse_args(argv)
    if args.mode == "throughput":
        hp = {k: json.loads(v) if v[:1].isdigit() else v for k, v in (kv.split("=", 1) for kv in args.hp)}
        variants = args.variants.split(",") if args.variants else None
        print(json.dumps(throughput(args.steps, args.num_envs, args.threads, variants, hp), indent=1))
    else:
        print(reference_training(args.out, args.total_steps, args.seed, args.scenario))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
