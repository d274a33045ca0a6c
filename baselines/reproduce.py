"""Reproduce the paper's experiments: every paper scenario with its law, in both settings.

``reproduce(out_dir)`` (or ``python -m baselines.reproduce --out DIR``) drives the batched
:class:`~swarm_env.world.World` with each policy's ``act_batch`` through the episode loop
(:func:`swarm_env.episodes.run_episodes`) and writes

| file | content |
| --- | --- |
| ``results.md`` | one row per claim of the paper and information set (``observe="full"`` and ``"paper"``): scenario, the paper's figure, the information used, ours (faithful, tuned) over every agent (mean / worst / agents off by more than 5%); the tuned laws on held-out (start-jittered) starts; then the speeds the laws command |
| ``fig01_single_surface.png`` ... ``fig12_3d_error.png`` | the counterparts of the paper's Figs. 1-12 (tuned law on the full set; the faithful one, and the paper set, where the paper's figure compares); error plots show the mean and the worst of all agents |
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

from baselines.policies import both_ways, make_policy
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
    each of ``snapshot_times``. ``both_ways=True`` (a constant): half the agents travel the
    other way (:func:`baselines.policies.both_ways`)."""
    config = make_config(scenario, **(overrides or {}))
    n_env = len(policy_names)
    world = World(config, num_envs=n_env)
    build = both_ways if constants.pop("both_ways", False) else make_policy
    policy = episodes.PolicyPerEnv([build(name, world, **constants) for name in policy_names])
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
#: (key, scenario, law, overrides, constants, snapshot times); each runs faithful and tuned, on
#: both information sets (:data:`INFORMATION`)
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
    ("curve_kc0", "paper_3d_curve", "snake", {}, {"k_c": 0.0}, ()),
    ("curve_both", "paper_3d_curve", "snake", {}, {"both_ways": True}, ()),
    ("curve_both_kc0", "paper_3d_curve", "snake", {}, {"both_ways": True, "k_c": 0.0}, ()),
    ("time_varying_3d", "paper_3d_time_varying", "snake", {}, {}, ()),
    ("deforming_3d", "paper_3d_deforming", "snake", {}, {}, ()),
]
#: The information sets every run is made on (the scenarios' ``observe``): the env's richest set,
#: and what the paper's agents know (:mod:`swarm_env.parts.observation`).
INFORMATION = ("full", "paper")
SETTINGS = ("faithful", "tuned")


def run_all(quick: bool = False, progress: bool = True) -> dict[tuple[str, str, str], Run]:
    """Every run of the plan, keyed ``(key, setting, information)``: faithful and tuned side by
    side in one batched world per information set; ``quick`` caps each at 120 steps."""
    from tqdm import tqdm

    runs: dict[tuple[str, str, str], Run] = {}
    jobs = [(entry, info) for entry in _PLAN for info in INFORMATION]
    for (key, scenario, law, overrides, constants, snaps), info in tqdm(jobs, desc="reproduce", disable=not progress, unit="run"):
        names = [f"{law}-faithful", law]
        pair = run_episodes(scenario, names, 120 if quick else None, snaps, {**overrides, "observe": info}, **constants)
        runs[key, "faithful", info], runs[key, "tuned", info] = pair
    return runs


# ---------------------------------------------------------------------------------------- held out
#: Starts the tuned constants were not chosen on (they were measured on seed 0 of the unjittered
#: scenarios): Gaussian start jitter of this standard deviation, on this many envs, reset with
#: this seed (:data:`_HELD_OUT`).
HELD_OUT_JITTER, HELD_OUT_ENVS, HELD_OUT_SEED = 0.02, 4, 1
#: (scenario label, scenario, overrides, law, both_ways, measured from t0); each runs the tuned law
#: on both information sets
_HELD_OUT: list[tuple[str, str, dict, str, bool, float]] = [
    ("paper_2d_swarm", "paper_2d_swarm", {}, "snake", False, 0.63),
    ("paper_2d_time_varying", "paper_2d_time_varying", {}, "snake", False, 1.0),
    ("paper_2d_time_varying (A0 = 0.15)", "paper_2d_time_varying", {"A0": 0.15}, "snake", False, 1.0),
    ("paper_3d_surface", "paper_3d_surface", {}, "snake", False, 1.0),
    ("paper_3d_time_varying", "paper_3d_time_varying", {}, "snake", False, 1.0),
    ("paper_3d_deforming", "paper_3d_deforming", {}, "snake", False, 1.0),
    ("paper_3d_curve (both ways)", "paper_3d_curve", {}, "snake", True, 1.0),
]


def held_out(progress: bool = True) -> list[dict]:
    """The tuned laws on held-out starts (:data:`HELD_OUT_JITTER` etc.): one row per entry of
    :data:`_HELD_OUT` and information set, with each env's :class:`SwarmError` after ``t0``
    (``values``) and how many envs had no agent off by more than 5%."""
    from tqdm import tqdm

    rows = []
    jobs = [(entry, info) for entry in _HELD_OUT for info in INFORMATION]
    for (label, scenario, overrides, law, two_ways, t0), info in tqdm(jobs, desc="held out", disable=not progress, unit="run"):
        config = make_config(scenario, **{**overrides, "observe": info, "start_jitter": HELD_OUT_JITTER})
        world = World(config, num_envs=HELD_OUT_ENVS)
        policy = (both_ways if two_ways else make_policy)(law, world)
        run = episodes.run_episodes(world, policy, seed=HELD_OUT_SEED)
        selected = run.t[1:, 0] >= t0 - 1e-9
        errors = [swarm_error(run.relative_error[1:][selected, e]) for e in range(HELD_OUT_ENVS)]
        rows.append({"scenario": label, "information": info, "t0": t0, "values": errors,
                     "met": sum(e.over_5pct == 0 for e in errors)})
    return rows


# ---------------------------------------------------------------------------------------- claims
def _pct(x: float) -> str:
    return "n/a" if not math.isfinite(x) else f"{100 * x:.2f}%"


@dataclass(frozen=True)
class SwarmError:
    """A claim measured over every agent: the mean of all agents' relative errors over the
    selected steps, the worst (largest over agents and steps), and how many agents were off by
    more than 5% at some selected step, of ``agents``."""

    mean: float
    worst: float
    over_5pct: int
    agents: int

    def __str__(self) -> str:
        return f"{_pct(self.mean)} / {_pct(self.worst)} / {self.over_5pct} of {self.agents}"


def swarm_error(errors: np.ndarray) -> SwarmError:
    """:class:`SwarmError` of relative errors ``(T, N)`` (the selected steps, every agent);
    ``ValueError`` if no step is selected."""
    errors = np.asarray(errors, dtype=np.float64)
    if errors.ndim != 2 or errors.shape[0] == 0:
        raise ValueError(f"swarm_error needs errors shaped (steps >= 1, agents), got shape {errors.shape}")
    return SwarmError(float(errors.mean()), float(errors.max()), int((errors.max(axis=0) > 0.05).sum()), errors.shape[1])


def _window(r: Run, t0: float, t1: float = math.inf) -> np.ndarray:
    sel = (r.times >= t0 - 1e-9) & (r.times <= t1 + 1e-9)
    if not sel.any():
        raise ValueError(f"the run ends at t = {r.times[-1]:.2f}, before t = {t0}")
    return r.errors[sel]


def after(t0: float, t1: float = math.inf):
    """Measure: :func:`swarm_error` over every agent for ``t0 <= t <= t1``."""
    return lambda r: swarm_error(_window(r, t0, t1))


def at(t: float):
    """Measure: :func:`swarm_error` of every agent at the step nearest ``t``."""
    def measure(r: Run) -> SwarmError:
        if r.times[-1] < t - 1e-9:
            raise ValueError(f"the run ends before t = {t}")
        return swarm_error(r.errors[r.at(t)][None])

    return measure


def named_after(t0: float):
    """Measure: the named agent alone (the paper's figure), mean / worst for ``t >= t0``."""
    def measure(r: Run) -> tuple[float, float]:
        e = _window(r, t0)[:, r.named]
        return float(e.mean()), float(e.max())

    return measure


def min_pair(r: Run) -> float:
    """Measure: the closest approach of two agents over the whole run."""
    return float(np.min(r.min_pair))


def _text(value) -> str:
    if isinstance(value, SwarmError):
        return str(value)
    if isinstance(value, tuple):
        return " / ".join(_pct(v) for v in value)
    return f"{value:.3f}"


#: (key, scenario label, claim, the paper's figure, measure); the claims of the paper, each
#: measured over every agent (mean / worst / agents off by more than 5%), the named agent of a
#: figure as an extra row.
_CLAIMS = [
    ("single", "paper_2d_single", "Figs. 1-2: the agent reaches the circle and follows it (t >= 1)",
     "accurately (no figure)", after(1.0)),
    ("expanding", "paper_2d_expanding", "Fig. 3: three agents follow the circle expanding at v0 = 2 (0.2 <= t <= 1.5)",
     "follow it (no figure)", after(0.2, 1.5)),
    ("expanding", "paper_2d_expanding", "the same for 1.5 <= t <= 3 (R = 5 to 8; C - C0 observed in float64)",
     "follow it (no figure)", after(1.5, 3.0)),
    ("sparsing_off", "paper_2d_sparsing", "Fig. 4a: no sparsing, closest approach of two agents", "trajectories independent", min_pair),
    ("sparsing_on", "paper_2d_sparsing", "Fig. 4b: with sparsing, closest approach of two agents (min distance 0.05)",
     "agents repel", min_pair),
    ("swarm", "paper_2d_swarm", "Figs. 5-6: all 25 agents on the circle at t = 0.63", "every agent within 5%", at(0.63)),
    ("swarm", "paper_2d_swarm", "Fig. 7: every agent for t >= 0.63", "below 2% (one agent shown)", after(0.63)),
    ("swarm", "paper_2d_swarm", "Fig. 7's agent (starts at 3 pi/4) alone, t >= 0.63: mean / worst", "below 2%", named_after(0.63)),
    ("swarm", "paper_2d_swarm", "closest approach of two agents (sparsing on; min distance 0.05)", "(not given)", min_pair),
    ("time_varying", "paper_2d_time_varying", "Fig. 9: A0 = 0.1, every agent for t >= 1", "mean 3.6%, below 5%", after(1.0)),
    ("time_varying", "paper_2d_time_varying", "Fig. 9's agent 0 alone, t >= 1: mean / worst", "3.6% / below 5%", named_after(1.0)),
    ("time_varying_015", "paper_2d_time_varying (A0 = 0.15)", "A0 = 0.15, every agent for t >= 1", "mean 5.3%", after(1.0)),
    ("time_varying", "paper_2d_time_varying", "closest approach of two agents (sparsing on)", "(not given)", min_pair),
    ("surface", "paper_3d_surface", "eq. (ELtemp): the surface expands onto the sphere, every agent for t >= 1", "(no figure)", after(1.0)),
    ("surface", "paper_3d_surface", "the same at the last step", "(no figure)", lambda r: swarm_error(r.errors[-1:])),
    ("curve", "paper_3d_curve", "Figs. 10-11: 14 agents travel the curve, every agent for t >= 1", "(no figure; within 5%)", after(1.0)),
    ("curve_kc0", "paper_3d_curve (k_c = 0)", "the same without the pull k_c * curve_offset", "(no figure; within 5%)", after(1.0)),
    ("curve_both", "paper_3d_curve (both ways)", "the curve travelled in opposite directions (agents 7-13 go -phi), every agent for t >= 1",
     "(no figure; within 5%)", after(1.0)),
    ("curve_both_kc0", "paper_3d_curve (both ways, k_c = 0)", "the same without the pull k_c * curve_offset",
     "(no figure; within 5%)", after(1.0)),
    ("curve", "paper_3d_curve", "closest approach of two agents (sparsing on)", "(not given)", min_pair),
    ("curve_both", "paper_3d_curve (both ways)", "closest approach of two agents (sparsing on, no governor)", "(not given)", min_pair),
    ("time_varying_3d", "paper_3d_time_varying", "Fig. 12: every agent for t >= 1", "below 5% (one agent shown)", after(1.0)),
    ("time_varying_3d", "paper_3d_time_varying", "Fig. 12's agent 54 alone, t >= 1: mean / worst", "below 5%", named_after(1.0)),
    ("time_varying_3d", "paper_3d_time_varying", "the same at the last step, every agent", "below 5%", lambda r: swarm_error(r.errors[-1:])),
    ("deforming_3d", "paper_3d_deforming", "the sphere deformed by the motions of eq. (initsp), every agent for t >= 1",
     "(no figure; \"slight deformations\")", after(1.0)),
    ("deforming_3d", "paper_3d_deforming", "the same at the last step", "(no figure)", lambda r: swarm_error(r.errors[-1:])),
]


def claims(runs: dict[tuple[str, str, str], Run]) -> list[dict]:
    """One row per claim and information set: ``scenario``, ``claim``, ``paper``,
    ``information``, the text of ``faithful`` and ``tuned``, and in ``values`` the measured
    figures (a :class:`SwarmError`, a ``(mean, worst)`` pair of the named agent, or a distance;
    None where the run was too short)."""
    rows: list[dict] = []
    for key, scenario, claim, paper, measure in _CLAIMS:
        for info in INFORMATION:
            if (key, "tuned", info) not in runs:
                continue
            values, texts = {}, {}
            for setting in SETTINGS:
                try:
                    values[setting] = measure(runs[key, setting, info])
                    texts[setting] = _text(values[setting])
                except (ValueError, IndexError):
                    values[setting], texts[setting] = None, "n/a (run too short)"
            rows.append({"scenario": scenario, "claim": claim, "paper": paper, "information": info, **texts, "values": values})
    return rows


def speed_rows(runs: dict[tuple[str, str, str], Run]) -> list[dict[str, str]]:
    """The largest speed each law commands per run, and how often the env clipped it."""
    out = []
    for (key, _setting, info), r in runs.items():
        out.append({
            "run": key, "scenario": r.scenario, "policy": r.policy, "information": info, "max_speed": f"{r.max_speed:.1f}",
            "v_max": f"{r.config.v_max:g}", "clipped": f"{100 * r.clipped_fraction:.2f}%",
        })
    return out


def write_results(path: str, rows: list[dict], speeds: list[dict[str, str]], quick: bool, held: list[dict] | None = None) -> None:
    """Write the reproduction's Markdown report to ``path``: the table of the paper's claims
    (``rows``), the held-out starts (``held``, if given) and the speeds the laws commanded."""
    lines = [
        "# Reproduction of Triandaf & Schwartz (2005)",
        "",
        "Generated by `swarm-env reproduce` (`baselines.reproduce`)" + (" (quick run: 120 steps per episode)" if quick else "") + ".",
        "Relative error as in the env (`world.sensing.relative_error`, distance to the boundary over its radius).",
        "Each claim is measured over every agent: **mean / worst / agents off by more than 5%** (the mean of all",
        "agents' errors over the steps named, the largest error of any agent at any of them, and how many agents",
        "were off by more than 5% at some step); the agent a figure of the paper names is an extra row.",
        "",
        "Information used: `full` is the env's default observation (`observe=\"full\"`, with `grad_C0` and on the",
        "curve `curve_offset` and `curve_tangent`); `paper` is what the paper's agents know (`observe=\"paper\"`:",
        "C, grad C, C0, links and nearby agents), where the laws descend P = f(C) along grad C and, on a ring,",
        "travel along the chord through their ring neighbours.",
        "",
        "Faithful: the paper's literal law with its sign fixes (PAPER_NOTES items 1-2), unit gain on grad P,",
        "tangent along perp(grad C), Cr = 10; like every law here it is stepped with forward Euler (the paper",
        "integrates eq. (1) with Runge-Kutta), with this project's h = 0.1 and sparsing cutoff R = 0.3, over the",
        "4 nearest agents only. Tuned: the settings table of `baselines.policies` (on the paper set with its",
        "PAPER_SET_DEFAULTS). \"After arrival\" is t >= 1 (t >= 0.63 for the 2D swarm's Fig. 7). Sparsing is on in",
        "every snake run.",
        "",
        "| scenario | claim | paper | information used | faithful | tuned |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {r['scenario']} | {r['claim']} | {r['paper']} | {r['information']} | {r['faithful']} | {r['tuned']} |" for r in rows
    ]
    if held:
        lines += [
            "",
            "## Held-out starts (tuned laws)",
            "",
            "The tuned constants were chosen on seed 0 of the unjittered scenarios. Here each run starts with Gaussian",
            f"jitter of standard deviation {HELD_OUT_JITTER} on every coordinate, on {HELD_OUT_ENVS} envs reset with seed {HELD_OUT_SEED};",
            "each env's figure is **mean / worst / agents off by more than 5%** after the time named.",
            "",
            "| scenario | information used | from t | envs with every agent within 5% | each env |",
            "| --- | --- | --- | --- | --- |",
        ]
        lines += [
            f"| {h['scenario']} | {h['information']} | {h['t0']:g} | {h['met']} of {len(h['values'])} | "
            + "; ".join(str(v) for v in h["values"]) + " |"
            for h in held
        ]
    lines += [
        "",
        "## Speeds commanded by the laws (before the env clips them to v_max)",
        "",
        "| run | scenario | policy | information used | max speed | v_max | clipped commands |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    lines += [
        f"| {s['run']} | {s['scenario']} | {s['policy']} | {s['information']} | {s['max_speed']} | {s['v_max']} | {s['clipped']} |"
        for s in speeds
    ]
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
    for k, (label, r) in enumerate(series):
        colour = f"C{k}"
        ax.semilogy(r.times, np.maximum(r.errors.mean(axis=1), 1e-6), lw=0.9, color=colour, label=f"{label}: mean of all agents")
        ax.semilogy(r.times, np.maximum(r.errors.max(axis=1), 1e-6), lw=0.6, ls="--", color=colour, label=f"{label}: worst agent")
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

    tuned = {k: r for (k, s, info), r in runs.items() if s == "tuned" and info == "full"}
    faithful = {k: r for (k, s, info), r in runs.items() if s == "faithful" and info == "full"}
    paper = {k: r for (k, s, info), r in runs.items() if s == "tuned" and info == "paper"}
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

    _error_plot(out("fig07_swarm_error.png"),
                [("faithful", faithful["swarm"]), ("tuned", tuned["swarm"]), ("tuned, paper set", paper["swarm"])],
                "Fig. 7: every agent, paper_2d_swarm", 0.02)
    _error_plot(out("fig09_time_varying_error.png"),
                [("faithful A0=0.1", faithful["time_varying"]), ("tuned A0=0.1", tuned["time_varying"]),
                 ("tuned A0=0.1, paper set", paper["time_varying"]), ("tuned A0=0.15", tuned["time_varying_015"])],
                "Fig. 9: every agent, paper_2d_time_varying", 0.036)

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

    _error_plot(out("fig12_3d_error.png"),
                [("faithful", faithful["time_varying_3d"]), ("tuned", tuned["time_varying_3d"]),
                 ("tuned, paper set", paper["time_varying_3d"])],
                "Fig. 12: every agent, paper_3d_time_varying", 0.05)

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
    held = [] if quick else held_out(progress=progress)
    write_results(os.path.join(out_dir, "results.md"), rows, speed_rows(runs), quick, held)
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
        print(f"{r['scenario']:36s} {r['information']:5s} | faithful {r['faithful']:>26s} | tuned {r['tuned']:>26s}")
    print(f"wrote {os.path.join(args.out, 'results.md')} and the figures")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
