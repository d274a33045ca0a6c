"""The benchmark's tasks and suites, declared as data: ``swarm-env benchmark --list`` prints them.

A :class:`Task` is a scenario with its overrides, a held-out seed, an episode count, the window
its tracking figures are taken over, the scripted laws it is compared with and, for the paper's
tasks, the paper's claim. Every task of a suite is listed once in :data:`TASKS`; a suite is the
tasks whose ``suite`` it names (``all`` is every task).

| suite | tasks | start jitter |
| --- | --- | --- |
| ``paper`` | every claim of the paper (Secs. II, IV, V), each on both information sets (``observe="full"`` and ``"paper"``) | 0.02 (the reproduction's held-out starts) |
| ``swarm`` | ``paper_2d_swarm`` at N = 10, 25, 50, 100 (start ring at the N = 25 spacing); the moving field at A0 = 0.1, 0.15 | 0.05 |
| ``faults`` | the four fault scenarios (noise, failures, message loss, lag) | 0.05 |
| ``beyond`` | ``random_field_2d``, ``ellipse_2d``, ``gyre_2d``, ``random_gyre_2d`` (each also with the flow observed), ``split_merge_2d`` | 0.05 |
| ``3d`` | the surface, the moving and deforming sphere, the curve | 0.05 |

**Seeds.** Every task resets its episodes with :data:`SEED` (env ``e`` of the batch is episode
``e``). Training (``swarm-env train``) evaluates on seed 12345 and trains from seed 0 upwards; no
training or validation run uses :data:`SEED`, so the benchmark's episodes are held out.

**Episode counts** were chosen from the measured spread of each task's mean error under its
reference law (``swarm-env benchmark --calibrate``, 16 pilot episodes on another seed): the
smallest of 8, 16 or 32 whose 95% interval half-width ``1.96 sd / sqrt(n)`` is at most 5% of the
mean, else 32. The widths they bought are in the results (``low``, ``high`` of every figure).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

#: The held-out reset seed of every task (see the module docstring).
SEED = 20_261_219
#: The calibration pilot's seed (not :data:`SEED`, so the counts are not chosen on the benchmark's episodes).
PILOT_SEED = 777
SUITES = ("paper", "swarm", "faults", "beyond", "3d")
#: The scripted laws the tasks past the paper's are compared with, when they can act on it (a law
#: that does not fit a task's layout shows ``n/a`` with the reason). The paper's tasks take the
#: paper's law, tuned and faithful to its text.
LAWS = ("snake", "gradient-tangent")


@dataclass(frozen=True)
class Claim:
    """What the paper says about a task, and the figure of ours it is read against."""

    text: str
    metric: str = "window_error"


@dataclass(frozen=True)
class Task:
    """One benchmark task (see the module docstring)."""

    name: str
    suite: str
    scenario: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    episodes: int = 16
    #: the tracking window ``[t0, t1]`` (None: the second half of the episode, to the end)
    t0: float | None = None
    t1: float | None = None
    laws: tuple[str, ...] = LAWS
    #: the law the paper's claim is about, the reference of the calibration
    reference: str = "snake"
    claim: Claim | None = None
    seed: int = SEED

    def describe(self) -> str:
        over = ", ".join(f"{k}={v!r}" for k, v in self.overrides.items())
        return f"{self.scenario}({over})" if over else self.scenario


def _paper(name, scenario, t0, claim, episodes, reference="snake", t1=None, **overrides) -> list[Task]:
    """The paper task ``name`` on both information sets (``episodes``: full, paper), with the
    paper's law in its two settings (tuned, and faithful to the paper's text)."""
    return [
        Task(f"{name}/{info}", "paper", scenario, {**overrides, "observe": info, "start_jitter": 0.02},
             episodes=n, t0=t0, t1=t1, laws=(reference, f"{reference}-faithful"), reference=reference, claim=Claim(claim))
        for info, n in zip(("full", "paper"), episodes)
    ]


def _swarm_size(n: int, episodes: int) -> Task:
    # the start ring keeps the agents' spacing of N = 25 on the radius-0.4 ring
    return Task(f"swarm_n{n}", "swarm", "paper_2d_swarm",
                {"n_agents": n, "start_radius": max(0.4, 0.4 * n / 25), "start_jitter": 0.05}, episodes=episodes)


TASKS: tuple[Task, ...] = (
    # -- paper: Sec. II (eq. 1, eq. 4, Fig. 3), Sec. IV (Figs. 5-9), Sec. V (Figs. 10-12)
    *_paper("single", "paper_2d_single", 1.0, "Figs. 1-2: the agent reaches the circle and follows it", (8, 8), "gradient-tangent"),
    *_paper("expanding", "paper_2d_expanding", 0.2, "Fig. 3: three agents follow the circle expanding at v0 = 2", (8, 8), "gradient-tangent", t1=1.5),
    *_paper("sparsing", "paper_2d_sparsing", 1.0, "Fig. 4b: with sparsing the agents repel (min distance 0.05)", (8, 8), "gradient-tangent"),
    *_paper("swarm", "paper_2d_swarm", 0.63, "Figs. 5-7: all 25 agents on the circle by t = 0.63, below 2% after", (32, 8)),
    *_paper("time_varying", "paper_2d_time_varying", 1.0, "Fig. 9: A0 = 0.1, mean 3.6%, below 5%", (16, 8)),
    *_paper("time_varying_015", "paper_2d_time_varying", 1.0, "A0 = 0.15: mean 5.3%", (32, 8), A0=0.15),
    *_paper("surface", "paper_3d_surface", 1.0, "eq. (ELtemp): the surface expands onto the sphere (no figure)", (8, 8)),
    *_paper("curve", "paper_3d_curve", 1.0, "Figs. 10-11: 14 agents travel the curve (within 5%)", (32, 16)),
    *_paper("time_varying_3d", "paper_3d_time_varying", 1.0, "Fig. 12: below 5% (one agent shown)", (16, 8)),
    *_paper("deforming_3d", "paper_3d_deforming", 1.0, "Sec. V: the sphere 'undergoes slight deformations' (no figure)", (16, 8)),
    # -- swarm: sizes and the moving field (Sec. IV)
    _swarm_size(10, 32),
    _swarm_size(25, 32),
    _swarm_size(50, 32),
    _swarm_size(100, 8),
    Task("moving_a010", "swarm", "paper_2d_time_varying", {"A0": 0.1, "start_jitter": 0.05}, episodes=32),
    Task("moving_a015", "swarm", "paper_2d_time_varying", {"A0": 0.15, "start_jitter": 0.05}, episodes=32),
    # -- faults
    *(Task(f"fault_{f}", "faults", f"paper_2d_swarm_{f}", {"start_jitter": 0.05}, episodes=n)
      for f, n in (("noisy", 8), ("failures", 16), ("lossy", 32), ("lag", 32))),
    # -- beyond the paper
    Task("random_field", "beyond", "random_field_2d", {"start_jitter": 0.05}, episodes=32),
    Task("ellipse", "beyond", "ellipse_2d", {"start_jitter": 0.05}, episodes=32),
    Task("gyre", "beyond", "gyre_2d", {"start_jitter": 0.05}, episodes=8),
    Task("random_gyre", "beyond", "random_gyre_2d", {"start_jitter": 0.05}, episodes=32),
    # the same two worlds with the flow observed (the information set the gyre's learned policy uses)
    Task("gyre_flow", "beyond", "gyre_2d", {"start_jitter": 0.05, "observe_flow": True}, episodes=8),
    Task("random_gyre_flow", "beyond", "random_gyre_2d", {"start_jitter": 0.05, "observe_flow": True}, episodes=32),
    Task("split_merge", "beyond", "split_merge_2d", {"start_jitter": 0.05}, episodes=32),
    # -- 3D
    Task("surface_3d", "3d", "paper_3d_surface", {"start_jitter": 0.05}, episodes=8),
    Task("moving_3d", "3d", "paper_3d_time_varying", {"start_jitter": 0.05}, episodes=16),
    Task("deforming_3d", "3d", "paper_3d_deforming", {"start_jitter": 0.05}, episodes=16),
    Task("curve_3d", "3d", "paper_3d_curve", {"start_jitter": 0.05}, episodes=16),
)


def suite_tasks(suite: str) -> list[Task]:
    """The tasks of ``suite`` (one of :data:`SUITES`, or ``all``)."""
    if suite == "all":
        return list(TASKS)
    if suite not in SUITES:
        raise ValueError(f"unknown suite {suite!r}; expected one of: {', '.join((*SUITES, 'all'))}")
    return [t for t in TASKS if t.suite == suite]


def window_text(t0: float | None, t1: float | None) -> str:
    """A task's tracking window in words: ``second half``, ``t >= 1`` or ``t >= 0.2, t <= 1.5``."""
    return "second half" if t0 is None else f"t >= {t0:g}" + (f", t <= {t1:g}" if t1 else "")


def task_table() -> str:
    """The tasks as a Markdown table (``swarm-env benchmark --list``)."""
    lines = ["| suite | task | scenario (overrides) | episodes | window | laws |", "| --- | --- | --- | --- | --- | --- |"]
    for t in TASKS:
        lines.append(f"| {t.suite} | {t.name} | {t.describe()} | {t.episodes} | {window_text(t.t0, t.t1)} | {', '.join(t.laws)} |")
    return "\n".join(lines)


def _check_unique() -> None:
    names = [t.name for t in TASKS]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"benchmark task names must be unique, repeated: {dup}")


_check_unique()
