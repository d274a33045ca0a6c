"""Reproduce the paper's experiments: every paper scenario with its law, in both settings.

``reproduce(out_dir)`` (or ``python -m baselines.reproduce --out DIR``) drives the batched
:class:`~swarm_env.world.World` with each policy's ``act_batch`` through the episode loop
(:func:`swarm_env.episodes.run_episodes`) and writes

| file | content |
| --- | --- |
| ``results.md`` | one row per claim of the paper: scenario, the paper's figure, ours (faithful, tuned); then the speeds the laws command |
| ``fig01_single_surface.png`` ... ``fig12_3d_error.png`` | the counterparts of the paper's Figs. 1-12 (tuned law; the faithful one where the paper's figure compares) |
| ``fig_surface.png`` | the 3D surface swarm of ``paper_3d_surface`` (no figure in the paper) |

Relative error is the env's (``world.sensing.relative_error``: distance to the boundary over its
radius; PAPER_NOTES item 8). "After arrival" means ``t >= 1`` (``t >= 0.63`` for the 2D swarm,
whose figures end there). Runs use the env's ``v_max``; the commanded speeds are measured before
the env clips them.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from baselines.policies import make_policy
from swarm_env import episodes
from swarm_env.scenarios import make_config
from swarm_env.world import World


@dataclass
class Run:
    """The record of one episode (env ``env_index`` of ``world``): times ``(T,)``, positions
    ``(T + 1, N, dim)``, relative errors ``(T, N)``, the largest commanded speed, the fraction of
    commands the env clipped, and the smallest pair distance per step."""

    scenario: str
    policy: str
    config: object
    times: np.ndarray
    positions: np.ndarray
    errors: np.ndarray
    max_speed: float
    clipped_fraction: float
    min_pair: np.ndarray
    world: World
    env_index: int = 0
    snapshots: dict[float, np.ndarray] = field(default_factory=dict)

    @property
    def named(self) -> int:
        return self.config.named_agent

    def after(self, t0: float) -> np.ndarray:
        return self.times >= t0 - 1e-9

    def at(self, t: float) -> int:
        return int(np.argmin(np.abs(self.times - t)))


def run_episodes(
    scenario: str,
    policy_names: Sequence[str],
    steps: int | None = None,
    snapshot_times: Sequence[float] = (),
    overrides: dict | None = None,
    **constants,
) -> list[Run]:
    """Run ``scenario`` once per policy name, all in one batched ``World`` reset with seed 0 (env
    ``e`` is driven by ``make_policy(policy_names[e], world, **constants)``), through
    :func:`swarm_env.episodes.run_episodes`; a snapshot is taken at the first step at or after
    each of ``snapshot_times``."""
    config = make_config(scenario, **(overrides or {}))
    n_env = len(policy_names)
    world = World(config, num_envs=n_env)
    policy = episodes.PolicyPerEnv([make_policy(name, world, **constants) for name in policy_names])
    run = episodes.run_episodes(world, policy, seed=0, steps=steps or None)
    times = run.t[1:]
    speeds = np.linalg.norm(run.actions, axis=-1)  # zero for dead agents: the loop commands them nothing
    snapshots: list[dict[float, np.ndarray]] = [{} for _ in range(n_env)]
    for t in sorted(snapshot_times):
        reached = np.flatnonzero(times[:, 0] >= t - 1e-9)
        if reached.size:
            for e in range(n_env):
                snapshots[e][t] = run.positions[reached[0] + 1, e]
    return [
        Run(
            scenario=scenario,
            policy=name,
            config=config,
            times=times[:, e],
            positions=run.positions[:, e],
            errors=run.relative_error[1:, e],
            max_speed=float(speeds[:, e].max()),
            clipped_fraction=float(run.speed_clipped[:, e].sum()) / max(1, len(times) * config.n_agents),
            min_pair=run.metrics["min_pair_distance"][1:, e],
            world=world,
            env_index=e,
            snapshots=snapshots[e],
        )
        for e, name in enumerate(policy_names)
    ]


# ---------------------------------------------------------------------------------------- plan
#: (key, scenario, law, overrides, constants, snapshot times); each runs faithful and tuned
_PLAN: list[tuple[str, str, str, dict, dict, tuple[float, ...]]] = [
    ("single", "paper_2d_single", "gradient-tangent", {}, {}, ()),
    ("expanding", "paper_2d_expanding", "gradient-tangent", {}, {}, (0.2, 1.0, 2.0, 3.0)),
    ("sparsing_off", "paper_2d_sparsing", "gradient-tangent", {}, {"sparsing": False}, ()),
    ("sparsing_on", "paper_2d_sparsing", "gradient-tangent", {}, {"sparsing": True}, ()),
    ("swarm", "paper_2d_swarm", "snake", {}, {}, (0.03, 0.23, 0.43, 0.63)),
    ("time_varying", "paper_2d_time_varying", "snake", {}, {}, (0.3, 0.7, 1.1, 1.5)),
    ("time_varying_015", "paper_2d_time_varying", "snake", {"A0": 0.15}, {}, ()),
    ("surface", "paper_3d_surface", "snake", {}, {}, ()),
    ("curve", "paper_3d_curve", "snake", {}, {}, ()),
    ("time_varying_3d", "paper_3d_time_varying", "snake", {}, {}, ()),
]


def run_all(quick: bool = False, progress: bool = True) -> dict[tuple[str, str], Run]:
    """Every run of the plan, faithful and tuned side by side; ``quick`` caps each at 120 steps."""
    from tqdm import tqdm

    runs: dict[tuple[str, str], Run] = {}
    for key, scenario, law, overrides, constants, snaps in tqdm(_PLAN, desc="reproduce", disable=not progress, unit="scenario"):
        names = [f"{law}-faithful", law]
        pair = run_episodes(scenario, names, 120 if quick else None, snaps, overrides, **constants)
        runs[key, "faithful"], runs[key, "tuned"] = pair
    return runs


# ---------------------------------------------------------------------------------------- claims
def _pct(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{100 * x:.2f}%"


def claims(runs: dict[tuple[str, str], Run]) -> list[dict[str, str]]:
    """One row per claim: ``scenario``, ``claim``, ``paper``, ``faithful``, ``tuned``."""
    rows: list[dict[str, str]] = []

    def row(key: str, scenario: str, claim: str, paper: str, measure) -> None:
        values = {}
        for setting in ("faithful", "tuned"):
            r = runs[key, setting]
            try:
                values[setting] = measure(r)
            except (ValueError, IndexError):
                values[setting] = "n/a (run too short)"
        rows.append({"scenario": scenario, "claim": claim, "paper": paper, **values})

    def named_after(t0: float, stat):
        def measure(r: Run) -> str:
            sel = r.after(t0)
            if not sel.any():
                raise ValueError
            return _pct(float(stat(r.errors[sel, r.named])))

        return measure

    def all_at(t: float):
        def measure(r: Run) -> str:
            if r.times[-1] < t - 1e-9:
                raise ValueError
            return _pct(float(r.errors[r.at(t)].max()))

        return measure

    def min_pair(r: Run) -> str:
        return f"{float(np.min(r.min_pair)):.3f}"

    row("single", "paper_2d_single", "Figs. 1-2: the agent reaches the circle and follows it (error after t = 1: mean / max)",
        "accurately (no figure)", lambda r: f"{named_after(1.0, np.mean)(r)} / {named_after(1.0, np.max)(r)}")
    def window_mean(t0: float, t1: float):
        def measure(r: Run) -> str:
            sel = (r.times >= t0 - 1e-9) & (r.times <= t1 + 1e-9)
            if not sel.any():
                raise ValueError
            return _pct(float(r.errors[sel].mean()))

        return measure

    row("expanding", "paper_2d_expanding", "Fig. 3: three agents follow the circle expanding at v0 = 2 (mean error, 0.2 <= t <= 1.5)",
        "follow it (no figure)", window_mean(0.2, 1.5))
    row("expanding", "paper_2d_expanding", "the same for 1.5 <= t <= 3 (R = 5 to 8: the field is flat to float32 there)",
        "follow it (no figure)", window_mean(1.5, 3.0))
    row("sparsing_off", "paper_2d_sparsing", "Fig. 4a: no sparsing, closest approach of two agents",
        "trajectories independent", min_pair)
    row("sparsing_on", "paper_2d_sparsing", "Fig. 4b: with sparsing, closest approach of two agents (min distance 0.05)",
        "agents repel", min_pair)
    row("swarm", "paper_2d_swarm", "Figs. 5-6: all 25 agents on the circle by t = 0.63 (largest error at t = 0.63)",
        "on the boundary", all_at(0.63))
    row("swarm", "paper_2d_swarm", "Fig. 7: agent starting at 3 pi/4, largest error for t >= 0.63",
        "below 2%", named_after(0.63, np.max))
    row("swarm", "paper_2d_swarm", "Fig. 7: the same agent, mean error for t >= 0.63", "(not given)", named_after(0.63, np.mean))
    row("swarm", "paper_2d_swarm", "closest approach of two agents (sparsing on; min distance 0.05)", "(not given)", min_pair)
    row("time_varying", "paper_2d_time_varying", "Fig. 9: A0 = 0.1, mean error of agent 0 for t >= 1", "3.6%", named_after(1.0, np.mean))
    row("time_varying", "paper_2d_time_varying", "Fig. 9: A0 = 0.1, largest error of agent 0 for t >= 1", "below 5%", named_after(1.0, np.max))
    row("time_varying_015", "paper_2d_time_varying (A0 = 0.15)", "A0 = 0.15, mean error of agent 0 for t >= 1", "5.3%", named_after(1.0, np.mean))
    row("time_varying", "paper_2d_time_varying", "closest approach of two agents (sparsing on)", "(not given)", min_pair)
    row("surface", "paper_3d_surface", "eq. (ELtemp): the surface expands onto the sphere (mean error of all agents, t >= 1)",
        "(no figure)", lambda r: _pct(float(r.errors[r.after(1.0)].mean())) if r.after(1.0).any() else _pct(float("nan")))
    row("surface", "paper_3d_surface", "named agent 54, mean error for t >= 1", "(not given)", named_after(1.0, np.mean))
    row("surface", "paper_3d_surface", "agents farther than 5% from the sphere at the end (of 125)", "(not given)",
        lambda r: str(int((r.errors[-1] > 0.05).sum())))
    row("curve", "paper_3d_curve", "Figs. 10-11: named agent travels the curve, mean error for t >= 1", "(no figure; target below 5%)", named_after(1.0, np.mean))
    row("curve", "paper_3d_curve", "Figs. 10-11: named agent, largest error for t >= 1", "(no figure; target below 5%)", named_after(1.0, np.max))
    row("curve", "paper_3d_curve", "closest approach of two agents (sparsing on)", "(not given)", min_pair)
    row("time_varying_3d", "paper_3d_time_varying", "Fig. 12: agent 54, largest error for t >= 1", "below 5%", named_after(1.0, np.max))
    row("time_varying_3d", "paper_3d_time_varying", "Fig. 12: agent 54, mean error for t >= 1", "(not given)", named_after(1.0, np.mean))
    return rows


def speed_rows(runs: dict[tuple[str, str], Run]) -> list[dict[str, str]]:
    """The largest speed each law commands per run, and how often the env clipped it."""
    out = []
    for (key, _setting), r in runs.items():
        out.append({
            "run": key, "scenario": r.scenario, "policy": r.policy, "max_speed": f"{r.max_speed:.1f}",
            "v_max": f"{r.config.v_max:g}", "clipped": f"{100 * r.clipped_fraction:.2f}%",
        })
    return out


def write_results(path: str, rows: list[dict[str, str]], speeds: list[dict[str, str]], quick: bool) -> None:
    lines = [
        "# Reproduction of Triandaf & Schwartz (2005)",
        "",
        "Generated by `baselines.reproduce`" + (" (quick run: 120 steps per episode)" if quick else "") + ".",
        "Relative error as in the env (`world.sensing.relative_error`, distance to the boundary over its radius).",
        "Faithful: the paper's literal law (unit gain on grad P = 2 (C - C0) grad C, tangent along perp(grad C),",
        "Cr = 10, with the sign fixes of PAPER_NOTES items 1-2). Tuned: the settings table of `baselines.policies`",
        "(adaptive goal gain k_n = 40 on grad(C - C0) capped at speed 10, tangent along perp(grad(C - C0)),",
        "Cr = 5 pushing along the boundary near it, ring spacing k_s = 10, a collision governor, speed cap 12;",
        "on the 3D curve a pull k_c = 50 along curve_offset and travel along curve_tangent).",
        "\"After arrival\" is t >= 1 (t >= 0.63 for the 2D swarm's Fig. 7 claims). Sparsing is on in every snake run.",
        "",
        "| scenario | claim | paper | faithful | tuned |",
        "| --- | --- | --- | --- | --- |",
    ]
    lines += [f"| {r['scenario']} | {r['claim']} | {r['paper']} | {r['faithful']} | {r['tuned']} |" for r in rows]
    lines += [
        "",
        "## Speeds commanded by the laws (before the env clips them to v_max)",
        "",
        "| run | scenario | policy | max speed | v_max | clipped commands |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    lines += [f"| {s['run']} | {s['scenario']} | {s['policy']} | {s['max_speed']} | {s['v_max']} | {s['clipped']} |" for s in speeds]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------- figures
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _trails(r: Run, upto: int | None = None) -> list[np.ndarray]:
    pos = r.positions if upto is None else r.positions[: upto + 1]
    return [pos[:, i] for i in range(pos.shape[1])]


def _draw_state(r: Run, ax, positions: np.ndarray, t: float, trails=None, title: str | None = None) -> None:
    """Draw run ``r`` at time ``t`` with agents at ``positions`` on ``ax`` via the env's Renderer."""
    from swarm_env.render import Renderer

    world, e = r.world, r.env_index
    saved = (world.positions.copy(), world.t.copy())
    world.positions[e] = positions
    world.t[e] = t
    world._sense()  # the renderer draws links and targets from the world's sensing
    try:
        Renderer(world, env_index=e).draw(ax, trails=trails, title=title)
    finally:
        world.positions[:], world.t[:] = saved
        world._sense()


def _error_plot(path: str, series: list[tuple[str, Run]], title: str, claim: float | None) -> None:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 3.5), dpi=90)
    for label, r in series:
        ax.semilogy(r.times, np.maximum(r.errors[:, r.named], 1e-6), lw=0.9, label=label)
    if claim is not None:
        ax.axhline(claim, color="k", ls="--", lw=0.8, label=f"paper: {100 * claim:g}%")
    ax.set_xlabel("t")
    ax.set_ylabel("relative error")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _single_surface(path: str, r: Run) -> None:
    """Fig. 1: the surface C(x, y) with the single agent's trajectory on it."""
    plt = _plt()
    g = np.linspace(-2.5, 2.5, 80)
    xx, yy = np.meshgrid(g, g)
    pts = np.stack([xx.ravel(), yy.ravel()], axis=-1)[None]
    c, _ = r.world.field.evaluate(np.repeat(pts, r.world.num_envs, axis=0), np.zeros(r.world.num_envs))
    c = c[r.env_index : r.env_index + 1]
    fig = plt.figure(figsize=(6, 5), dpi=90)
    ax = fig.add_subplot(111, projection="3d")
    ax.plot_surface(xx, yy, c[0].reshape(xx.shape), cmap="viridis", alpha=0.5, linewidth=0)
    traj = r.positions[:, 0]
    ct, _ = r.world.field.evaluate(np.repeat(traj[None], r.world.num_envs, axis=0), np.zeros(r.world.num_envs))
    ct = ct[r.env_index : r.env_index + 1]
    ax.plot(traj[::5, 0], traj[::5, 1], ct[0, ::5], "r*", ms=3)
    ax.set_title(f"Fig. 1: single agent from (0.3, 0.5) ({r.policy})", fontsize=9)
    fig.savefig(path)
    plt.close(fig)


def write_figures(out_dir: str, runs: dict[tuple[str, str], Run]) -> list[str]:
    """Write the PNGs of the module table; returns their paths."""
    plt = _plt()
    paths = []

    def out(name: str) -> str:
        p = os.path.join(out_dir, name)
        paths.append(p)
        return p

    tuned = {k: r for (k, s), r in runs.items() if s == "tuned"}
    faithful = {k: r for (k, s), r in runs.items() if s == "faithful"}
    _single_surface(out("fig01_single_surface.png"), tuned["single"])

    fig, axes = plt.subplots(1, 2, figsize=(10, 5), dpi=80)
    for ax, r in zip(axes, (faithful["single"], tuned["single"])):
        _draw_state(r, ax, r.positions[-1], r.times[-1], _trails(r), f"Fig. 2: top-down, {r.policy}")
    fig.savefig(out("fig02_single_topdown.png"))
    plt.close(fig)

    r = tuned["expanding"]
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), dpi=70)
    for ax, t in zip(axes, (0.2, 1.0, 2.0, 3.0)):
        if t in r.snapshots:
            k = r.at(t)
            _draw_state(r, ax, r.snapshots[t], t, _trails(r, k + 1), f"Fig. 3: t = {t}")
    fig.savefig(out("fig03_expanding.png"))
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 5), dpi=80)
    for ax, key, label in zip(axes, ("sparsing_off", "sparsing_on"), ("(a) no sparsing", "(b) sparsing")):
        r = tuned[key]
        _draw_state(r, ax, r.positions[-1], r.times[-1], _trails(r), f"Fig. 4{label}")
    fig.savefig(out("fig04_sparsing.png"))
    plt.close(fig)

    for fig_name, key, times in (("fig05_swarm_snapshots.png", "swarm", (0.03, 0.23, 0.43, 0.63)),
                                 ("fig08_time_varying_snapshots.png", "time_varying", (0.3, 0.7, 1.1, 1.5))):
        r = tuned[key]
        fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), dpi=70)
        for ax, t in zip(axes, times):
            if t in r.snapshots:
                _draw_state(r, ax, r.snapshots[t], t, None, f"{'Fig. 5' if key == 'swarm' else 'Fig. 8'}: t = {t}")
        fig.savefig(out(fig_name))
        plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 5), dpi=80)
    for ax, r in zip(axes, (faithful["swarm"], tuned["swarm"])):
        _draw_state(r, ax, r.positions[-1], r.times[-1], _trails(r), f"Fig. 6: top-down, {r.policy}")
    fig.savefig(out("fig06_swarm_topdown.png"))
    plt.close(fig)

    _error_plot(out("fig07_swarm_error.png"), [("faithful", faithful["swarm"]), ("tuned", tuned["swarm"])],
                "Fig. 7: agent starting at 3 pi/4, paper_2d_swarm", 0.02)
    _error_plot(out("fig09_time_varying_error.png"),
                [("faithful A0=0.1", faithful["time_varying"]), ("tuned A0=0.1", tuned["time_varying"]),
                 ("tuned A0=0.15", tuned["time_varying_015"])],
                "Fig. 9: agent 0, paper_2d_time_varying", 0.036)

    for fig_name, zoom in (("fig10_curve.png", None), ("fig11_curve_blowup.png", 0.45)):
        r = tuned["curve"]
        fig = plt.figure(figsize=(6, 6), dpi=80)
        ax = fig.add_subplot(111, projection="3d")
        upto = r.at(1.5) if zoom else None
        _draw_state(r, ax, r.positions[upto if upto is not None else -1], r.times[upto or -1], _trails(r, upto),
                    f"{'Fig. 11: blow-up, t <= 1.5' if zoom else 'Fig. 10'}: {r.policy}")
        if zoom:
            p = r.positions[upto, r.named]
            for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), p):
                setter(c - zoom, c + zoom)
            step = max(1, upto // 12)
            for i in range(r.positions.shape[1]):
                a = r.positions[: upto + 1 : step, i]
                d = np.diff(a, axis=0)
                ax.quiver(a[:-1, 0], a[:-1, 1], a[:-1, 2], d[:, 0], d[:, 1], d[:, 2], color="tab:red", lw=0.6)
        fig.savefig(out(fig_name))
        plt.close(fig)

    _error_plot(out("fig12_3d_error.png"), [("faithful", faithful["time_varying_3d"]), ("tuned", tuned["time_varying_3d"])],
                "Fig. 12: agent 54, paper_3d_time_varying", 0.05)

    r = tuned["surface"]
    fig = plt.figure(figsize=(6, 6), dpi=80)
    ax = fig.add_subplot(111, projection="3d")
    _draw_state(r, ax, r.positions[-1], r.times[-1], None, f"paper_3d_surface at t = {r.times[-1]:.2f} ({r.policy})")
    fig.savefig(out("fig_surface.png"))
    plt.close(fig)
    return paths


# ---------------------------------------------------------------------------------------- entry
def reproduce(out_dir: str, progress: bool = True, quick: bool = False) -> list[dict[str, str]]:
    """Run everything, write ``out_dir/results.md`` and the figures; return the claim rows."""
    os.makedirs(out_dir, exist_ok=True)
    runs = run_all(quick=quick, progress=progress)
    rows = claims(runs)
    write_results(os.path.join(out_dir, "results.md"), rows, speed_rows(runs), quick)
    write_figures(out_dir, runs)
    return rows


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m baselines.reproduce --out DIR [--quick] [--no-progress]``."""
    parser = argparse.ArgumentParser(prog="baselines.reproduce", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="reproduction", help="output directory (default: reproduction)")
    parser.add_argument("--quick", action="store_true", help="120 steps per run (a smoke test)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    rows = reproduce(args.out, progress=not args.no_progress, quick=args.quick)
    for r in rows:
        print(f"{r['scenario']:36s} paper {r['paper']:>22s} | faithful {r['faithful']:>18s} | tuned {r['tuned']:>18s}")
    print(f"wrote {os.path.join(args.out, 'results.md')} and the figures")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
