"""Speed of swarm_env against its peers, measured side by side in one run.

``swarm-env bench`` (or ``python -m benchmarks.bench``) prints a table and writes JSON.

| # | what | ours | peer |
| --- | --- | --- | --- |
| 1 | PettingZoo ParallelEnv, N = 25 | ``paper_2d_swarm``, env-steps/s | ``mpe2`` ``simple_spread`` (v4, or v3 before mpe2 1.2; N = 25, continuous) |
| 2 | batched core through ``swarm_env.vector_env``, E envs x 25 agents | agent-steps/s | VMAS ``dispersion``, ``n_agents=25``, CPU |
| 3 | the floor: ``C`` and ``grad C`` at the agents and their target points | full step / floor | |
| 4 | scaling in N (one env, proximity on) | ns per agent-step, N = 25 ... 10000 | |
| 5 | 3D: ``paper_3d_surface`` (125 agents) through the vector env | agent-steps/s | VMAS ``dispersion`` at the same E |
| 6 | SB3 PPO end to end (64x64 MLP, 8 envs x 25 agents, n_steps 64, batch 3200, 5 epochs) | agent-steps/s | |
| 7 | the native TorchRL env (``swarm_env.torchrl_env``), E = 1024 x 25, ``step_and_maybe_reset`` | agent-steps/s | the SB3 vector env, same E, same run |
| 8 | the flow-carried field: ``gyre_2d`` (puffs in the double gyre, level-set target), E = 1 and 64 | us per agent-step of ``World.step`` + ``observe`` | the paper field, ``paper_2d_swarm``, in the same child process (:mod:`benchmarks.flow_step`, one numba thread, thread CPU time) |

The machine is shared and noisy, so each figure is the median of ``--repeats`` runs and every ratio
is taken pair by pair (ours and the peer measured back to back) before its median. Peers come from
the optional ``bench`` extra (``pip install -e ".[bench]"``), TorchRL from the ``benchmarl`` extra;
a missing peer is reported, not faked.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np


def _rate(fn: Callable[[], None], work: float, min_time: float) -> float:
    """Units of ``work`` per second of ``fn``, timed for at least ``min_time`` seconds.

    The garbage left by the previous measurement (ours or a peer's) is collected first, so that
    neither side pays for the other's; collection during the timing stays in the figure."""
    gc.collect()
    fn()  # warm up (compilation, caches)
    calls, start = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time:
            return work * calls / elapsed


def _paired(ours: Callable[[], float], peer: Callable[[], float] | None, repeats: int) -> dict:
    """Median rates and the median of pairwise ratios."""
    a, b, ratios = [], [], []
    for _ in range(repeats):
        a.append(ours())
        if peer is not None:
            b.append(peer())
            ratios.append(a[-1] / b[-1])
    out = {"ours": statistics.median(a)}
    if peer is not None:
        out["peer"] = statistics.median(b)
        out["ratio"] = statistics.median(ratios)
    return out


# ---------------------------------------------------------------------------- 1. ParallelEnv vs mpe2
def parallel_ours(min_time: float) -> float:
    import swarm_env

    env = swarm_env.parallel_env("paper_2d_swarm", max_cycles=10**9)
    env.reset(seed=0)
    actions = {a: np.zeros(2, np.float32) for a in env.agents}
    return _rate(lambda: env.step(actions), 1, min_time)


def simple_spread_module():
    """mpe2's ``simple_spread``: ``simple_spread_v4`` since mpe2 1.2.0, ``simple_spread_v3`` before."""
    import importlib

    for version in ("v4", "v3"):
        try:
            return importlib.import_module(f"mpe2.simple_spread_{version}")
        except ImportError:
            continue
    raise ImportError("mpe2 has neither simple_spread_v4 nor simple_spread_v3")


def parallel_mpe2(min_time: float) -> float:
    env = simple_spread_module().parallel_env(N=25, continuous_actions=True, max_cycles=10**9)
    env.reset(seed=0)
    actions = {a: env.action_space(a).sample() for a in env.agents}
    return _rate(lambda: env.step(actions), 1, min_time)


# ---------------------------------------------------------------------------- 2, 5. batched vs VMAS
def vector_ours(scenario: str, num_envs: int, min_time: float) -> float:
    import swarm_env

    venv = swarm_env.vector_env(scenario, num_envs=num_envs, max_cycles=10**9)
    venv.reset()
    actions = np.zeros((venv.num_envs, venv.action_space.shape[0]), np.float32)
    return _rate(lambda: venv.step(actions), venv.num_envs, min_time)


def vmas_dispersion(num_envs: int, min_time: float, n_agents: int = 25) -> float:
    import torch
    import vmas

    env = vmas.make_env("dispersion", num_envs=num_envs, device="cpu", continuous_actions=True, n_agents=n_agents, seed=0)
    env.reset()
    actions = [torch.zeros(num_envs, 2) for _ in range(n_agents)]
    return _rate(lambda: env.step(actions), num_envs * n_agents, min_time)


# ---------------------------------------------------------------------------- 7. TorchRL env vs vector env
def torchrl_ours(scenario: str, num_envs: int, min_time: float) -> float:
    """Agent-steps/s of the native TorchRL env through ``step_and_maybe_reset``, the call
    TorchRL's rollouts and collectors make (zero actions, the TensorDict carried over)."""
    import torch

    import swarm_env

    env = swarm_env.torchrl_env(scenario, num_envs=num_envs, max_cycles=10**9)
    action = torch.zeros(env.action_spec["agents", "action"].shape)
    td = env.reset()
    td.set(("agents", "action"), action)
    state = {"td": td}

    def step() -> None:
        _, nxt = env.step_and_maybe_reset(state["td"])
        nxt.set(("agents", "action"), action)
        state["td"] = nxt

    return _rate(step, num_envs * env.n_agents, min_time)


# ---------------------------------------------------------------------------- 3. the sensing floor
def sensing_floor(scenario: str, num_envs: int, min_time: float) -> float:
    """Agent-steps/s of evaluating C and grad C at every agent and at its target point, alone."""
    from swarm_env import World, make_config
    from swarm_env.fields import concentration

    world = World(make_config(scenario), num_envs)
    world.reset(seed=0)
    f = world.field
    agents, targets = world.positions, world.sensing.sample.nearest

    def sense() -> None:
        concentration(agents, f.centres, f.sigma, f.weights, f.offset)
        concentration(targets, f.centres, f.sigma, f.weights, f.offset)

    return _rate(sense, num_envs * world.n_agents, min_time)


# ---------------------------------------------------------------------------- 4. scaling in N
def per_agent_ns(n_agents: int, min_time: float) -> float:
    from swarm_env import World, make_config

    # agents spread over the domain at a density like the paper's ring, proximity on (k = 4)
    world = World(make_config("paper_2d_swarm", n_agents=n_agents, max_cycles=10**9, domain_radius=1e9), 1)
    rng = np.random.default_rng(0)
    side = 0.1 * np.sqrt(n_agents)
    world.reset(seed=0, positions=rng.uniform(-side, side, (1, n_agents, 2)))
    actions = np.zeros((1, n_agents, 2))

    def step() -> None:
        world.step(actions)
        world.observe()

    return 1e9 / _rate(step, n_agents, min_time)


# ---------------------------------------------------------------------------- 6. PPO end to end
def ppo_throughput(total_steps: int) -> float:
    import torch
    from stable_baselines3 import PPO

    import swarm_env

    torch.set_num_threads(2)
    venv = swarm_env.vector_env("paper_2d_swarm", num_envs=8)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=3200, n_epochs=5, policy_kwargs={"net_arch": [64, 64]}, seed=0, verbose=0)
    model.learn(2 * venv.num_envs * 64)  # warm up
    start = time.perf_counter()
    model.learn(total_steps, reset_num_timesteps=False)
    return total_steps / (time.perf_counter() - start)


def first_call_seconds() -> dict:
    """Import, construction and first step in a fresh process (with the on-disk numba cache)."""
    code = (
        "import time; t = time.perf_counter()\n"
        "import numpy as np, swarm_env\n"
        "env = swarm_env.parallel_env(); env.reset(seed=0)\n"
        "env.step({a: np.zeros(2) for a in env.agents})\n"
        "print(time.perf_counter() - t)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return {"first_step_s": float(out.stdout.strip().splitlines()[-1])}


def _available(module: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(module) is not None


def _versions(names: tuple[str, ...]) -> dict[str, str | None]:
    """Installed versions of ``names`` (None where missing), for the record."""
    from importlib.metadata import PackageNotFoundError, version

    out: dict[str, str | None] = {}
    for name in names:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


TASK_GROUPS = ("parallel", "vector", "surface", "scaling", "first", "torchrl", "flow", "ppo")


def run(
    quick: bool = False,
    repeats: int = 5,
    out: str | None = "results/bench.json",
    skip_ppo: bool = False,
    only: tuple[str, ...] | None = None,
) -> dict:
    """Run every measurement (or the groups in ``only``, see ``TASK_GROUPS``) and return (and
    write) the results."""
    if only is not None:
        unknown = sorted(set(only) - set(TASK_GROUPS))
        if unknown:
            raise ValueError(f"unknown measurement(s) {unknown}; known: {list(TASK_GROUPS)}")
    from tqdm import tqdm

    t = 0.3 if quick else 1.0
    repeats = 1 if quick else repeats
    sizes = (1, 64) if quick else (1, 64, 1024)
    n_values = (25, 100, 1000) if quick else (25, 100, 1000, 10000)
    have_mpe, have_vmas, have_torchrl = _available("mpe2"), _available("vmas"), _available("torchrl")
    results: dict = {
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "repeats": repeats,
        "versions": _versions(("numpy", "numba", "torch", "mpe2", "vmas", "torchrl", "tensordict")),
    }
    tasks = ["parallel"] + [f"vector{e}" for e in sizes] + [f"surface{e}" for e in sizes] + ["scaling", "first"]
    if have_torchrl:
        tasks.append("torchrl")
    tasks.append("flow")
    missing = [name for name, have in (("mpe2", have_mpe), ("vmas", have_vmas), ("torchrl", have_torchrl)) if not have]
    if missing:  # reported, not faked: their columns stay empty, the TorchRL row is left out
        results["missing_peers"] = missing
        print(f"bench: not installed: {', '.join(missing)} (the bench and benchmarl extras)", file=sys.stderr)
    if not skip_ppo:
        tasks.append("ppo")
    if only is not None:
        tasks = [task for task in tasks if task.rstrip("0123456789") in only]
    bar = tqdm(tasks, desc="bench", unit="task")
    for task in bar:
        bar.set_postfix_str(task)
        if task == "parallel":
            results["parallel_env_steps_per_s"] = _paired(
                lambda: parallel_ours(t), (lambda: parallel_mpe2(t)) if have_mpe else None, repeats
            )
        elif task.startswith("vector"):
            e = int(task[6:])
            r = _paired(lambda e=e: vector_ours("paper_2d_swarm", e, t), (lambda e=e: vmas_dispersion(e, t)) if have_vmas else None, repeats)
            floor = _paired(lambda e=e: vector_ours("paper_2d_swarm", e, t), lambda e=e: sensing_floor("paper_2d_swarm", e, t), repeats)
            r["floor"] = floor["peer"]
            r["floor_multiple"] = 1.0 / floor["ratio"]
            r["latency_us"] = 1e6 * e * 25 / r["ours"]
            results[f"vector_E{e}"] = r
        elif task.startswith("surface"):
            e = int(task[7:])
            r = _paired(lambda e=e: vector_ours("paper_3d_surface", e, t), (lambda e=e: vmas_dispersion(e, t)) if have_vmas else None, repeats)
            floor = _paired(lambda e=e: vector_ours("paper_3d_surface", e, t), lambda e=e: sensing_floor("paper_3d_surface", e, t), repeats)
            r["floor"] = floor["peer"]
            r["floor_multiple"] = 1.0 / floor["ratio"]
            results[f"surface_E{e}"] = r
        elif task == "scaling":
            ns = {n: statistics.median(per_agent_ns(n, t) for _ in range(repeats)) for n in n_values}
            results["scaling_ns_per_agent_step"] = ns
            results["scaling_spread"] = max(ns.values()) / min(ns.values())
        elif task == "first":
            results["first_call"] = first_call_seconds()
        elif task == "torchrl":
            e = sizes[-1]
            # ours: the TorchRL env; peer: the SB3 vector env, back to back
            r = _paired(lambda e=e: torchrl_ours("paper_2d_swarm", e, t), lambda e=e: vector_ours("paper_2d_swarm", e, t), repeats)
            r["num_envs"] = e
            r["step_cost_vs_vector"] = 1.0 / r["ratio"]
            results["torchrl_env"] = r
        elif task == "flow":
            from benchmarks.flow_step import measure

            results["flow_field_us_per_agent_step"] = measure(threads=1)  # its own best of 7, in a child
        elif task == "ppo":
            results["ppo_agent_steps_per_s"] = ppo_throughput(20_000 if quick else 200_000)
    if out:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        Path(out).write_text(json.dumps(results, indent=2, default=str))
    return results


def table(results: dict) -> str:
    """The results as a Markdown table."""
    rows = ["| measurement | ours | peer | ratio | note |", "| --- | --- | --- | --- | --- |"]
    p = results.get("parallel_env_steps_per_s")
    if p:
        rows.append(f"| ParallelEnv N=25, env-steps/s | {p['ours']:,.0f} | {p.get('peer', float('nan')):,.0f} (mpe2 simple_spread) | {p.get('ratio', float('nan')):.0f}x | target >= 100x |")
    for key in sorted(k for k in results if k.startswith("vector_E")):
        r = results[key]
        e = key[8:]
        rows.append(
            f"| vector env E={e} x 25, agent-steps/s | {r['ours']:,.0f} | {r.get('peer', float('nan')):,.0f} (VMAS) | {r.get('ratio', float('nan')):.1f}x "
            f"| step = {r['floor_multiple']:.2f} x floor ({r['floor']:,.0f}/s); {r['latency_us']:.0f} us/step |"
        )
    for key in sorted(k for k in results if k.startswith("surface_E")):
        r = results[key]
        rows.append(
            f"| 3D surface E={key[9:]} x 125, agent-steps/s | {r['ours']:,.0f} | {r.get('peer', float('nan')):,.0f} (VMAS 2D) | {r.get('ratio', float('nan')):.1f}x "
            f"| step = {r['floor_multiple']:.2f} x floor |"
        )
    if "scaling_ns_per_agent_step" in results:
        ns = ", ".join(f"N={n}: {v:.0f}" for n, v in results["scaling_ns_per_agent_step"].items())
        rows.append(f"| ns per agent-step, one env | {ns} | | spread {results['scaling_spread']:.2f}x | target <= 1.5x |")
    if "torchrl_env" in results:
        r = results["torchrl_env"]
        rows.append(
            f"| TorchRL env E={r['num_envs']} x 25, agent-steps/s | {r['ours']:,.0f} | {r['peer']:,.0f} (SB3 vector env) "
            f"| {r['ratio']:.2f}x | step cost {r['step_cost_vs_vector']:.2f} x the vector env's; target <= 1.5x |"
        )
    if "flow_field_us_per_agent_step" in results:
        f = results["flow_field_us_per_agent_step"]
        for e in (1, 64):
            rows.append(
                f"| flow-carried field gyre_2d, E={e}, us per agent-step | {f[f'gyre_2d, E = {e}']:.2f} "
                f"| {f[f'paper_2d_swarm, E = {e}']:.2f} (paper field, paper_2d_swarm) | {f[f'gyre_2d / paper_2d_swarm, E = {e}']:.1f}x "
                "| one thread, same process; target <= 3x |"
            )
    if "ppo_agent_steps_per_s" in results:
        rows.append(f"| SB3 PPO end to end, agent-steps/s | {results['ppo_agent_steps_per_s']:,.0f} | | | target >= 50,000 |")
    if "first_call" in results:
        rows.append(f"| import + first step, fresh process | {results['first_call']['first_step_s']:.2f} s | | | numba cache on disk |")
    return "\n".join(rows)


def _groups(text: str) -> tuple[str, ...]:
    """``--only``: a comma-separated list of ``TASK_GROUPS``."""
    groups = tuple(g.strip() for g in text.split(",") if g.strip())
    unknown = [g for g in groups if g not in TASK_GROUPS]
    if not groups or unknown:
        raise argparse.ArgumentTypeError(f"expected names of {', '.join(TASK_GROUPS)}, got {text!r}")
    return groups


def main(argv: list[str] | None = None) -> int:
    from swarm_env.argtypes import positive_int

    parser = argparse.ArgumentParser(prog="swarm-env bench", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs, small batches, one repeat")
    parser.add_argument("--repeats", type=positive_int, default=5)
    parser.add_argument("--out", default="results/bench.json")
    parser.add_argument("--skip-ppo", action="store_true")
    parser.add_argument(
        "--only", type=_groups, default=None, help=f"comma-separated measurements to run, of {', '.join(TASK_GROUPS)}"
    )
    args = parser.parse_args(argv)
    results = run(quick=args.quick, repeats=args.repeats, out=args.out, skip_ppo=args.skip_ppo, only=args.only)
    print(table(results))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
