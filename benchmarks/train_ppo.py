"""PPO throughput and the reference training run (long: not part of the tests).

``python -m benchmarks.train_ppo throughput`` measures end-to-end training speed, rollout and
update together, in agent-steps per second, with the issue's setting: 8 worlds of 25 agents
(200 slots) under ``VecMonitor`` and ``VecNormalize``, SB3 PPO with ``n_steps = 64``,
``batch_size = 3200``, ``n_epochs = 5`` and a 64 x 64 MLP. It also times the env alone.

``python -m benchmarks.train_ppo train --out runs/ppo_paper`` runs the reference training of
:func:`agents.train.train` on ``paper_2d_swarm`` and then compares the best checkpoint with the
snake on held-out seeds (``agents.evaluate``), printing the table.
"""

from __future__ import annotations

import argparse
import json
import time

from swarm_env.frames import FRAMES


def throughput(steps: int, num_envs: int, frame: str, threads: int) -> dict[str, float]:
    """Agent-steps per second of PPO training and of the env alone."""
    import numpy as np
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    import swarm_env
    from agents.runs import set_threads

    set_threads(threads)
    raw = swarm_env.vector_env("paper_2d_swarm", num_envs=num_envs, frame=frame, start_jitter=0.05)
    venv = VecNormalize(VecMonitor(raw))
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=64,
        batch_size=3200,
        n_epochs=5,
        policy_kwargs={"net_arch": [64, 64]},
        device="cpu",
        seed=0,
    )
    model.learn(64 * raw.num_envs)  # warm-up
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    train_rate = steps / (time.perf_counter() - start)
    env = swarm_env.vector_env("paper_2d_swarm", num_envs=num_envs, frame=frame, start_jitter=0.05)
    env.reset()
    actions = np.random.default_rng(0).uniform(-0.2, 0.2, (env.num_envs, 2)).astype(np.float32)
    start = time.perf_counter()
    n = 500
    for _ in range(n):
        env.step(actions)
    env_rate = n * env.num_envs / (time.perf_counter() - start)
    return {"ppo_agent_steps_per_s": round(train_rate), "env_agent_steps_per_s": round(env_rate), "slots": raw.num_envs}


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
    t.add_argument("--frame", choices=FRAMES, default="gradient")
    t.add_argument("--threads", type=positive_int, default=1)
    r = sub.add_parser("train")
    r.add_argument("--out", default="runs/ppo_paper")
    r.add_argument("--total-steps", type=positive_int, default=15_000_000)
    r.add_argument("--seed", type=non_negative_int, default=0)
    r.add_argument("--scenario", default="paper_2d_swarm")
    args = p.parse_args(argv)
    if args.mode == "throughput":
        print(json.dumps(throughput(args.steps, args.num_envs, args.frame, args.threads)))
    else:
        print(reference_training(args.out, args.total_steps, args.seed, args.scenario))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
