"""# Boundary tracking (``swarm_env/Boundary-v3``)

| | |
| --- | --- |
| Import | ``from swarm_env import boundary_v1`` (or ``pettingzoo.make("parallel", "swarm_env/Boundary-v3")``) |
| Actions | continuous velocity commands |
| Parallel API | yes (``boundary_v1.parallel_env``); AEC through ``boundary_v1.env`` |
| Agents | ``agent_0`` ... ``agent_{N-1}`` (N = 25 in ``paper_2d_swarm``) |
| Action shape | ``(dim,)``, float32, in ``[-v_max, v_max]``; the norm is clipped to ``v_max`` |
| Observation shape | ``(D,)``, float32, see the table below and ``env.obs_layout`` |
| State shape | ``(N * (dim + 1) + 1,)``: positions, alive flags, time |

## Description
A swarm of point vehicles must find the boundary of a concentration field ``C`` and travel along
it, as in Triandaf & Schwartz, "A Collective Motion Algorithm for Tracking Time-Dependent
Boundaries". Each agent senses ``C`` and ``grad C`` where it is, knows the target level ``C0``
there, and hears its ring (or grid) neighbours and the agents near it. It never sees its absolute
position. Scenarios (``swarm_env.list_scenarios()``) set the field, the target, the swarm and
the links; any of their parameters can be overridden by keyword.

## Action space
The velocity ``dx/dt`` of the agent in the world frame, ``Box(-v_max, v_max, (dim,))``.
First-order kinematics: ``x <- x + dt * v`` (forward Euler), with ``|v|`` clipped to ``v_max``
(``infos[agent]["speed_clipped"]`` says when). ``step`` takes a dict with an action for every agent
in ``env.agents``. Actions for agents that are no longer in the episode (for instance those removed
in the previous step, whose last observations that step returned) are ignored, unchecked, as in
PettingZoo's own parallel envs (``aec_to_parallel``), so ``obs, *_ = env.step(policy(obs))`` runs
through removals. NaN, inf, a wrong shape or dtype for a living agent, a missing living agent or an
unknown agent name raise ``ValueError`` (:class:`~swarm_env.world.InvalidActionError`) and leave the
env unchanged. In the AEC version (``boundary_v1.env``) a done agent's last turn takes ``None``, and any
other action there is ignored the same way.

## Observation space
One flat float32 vector per agent, ``Box(-inf, inf, (D,))``; ``env.obs_layout`` maps each block's
name to its slice. The blocks are those of :mod:`swarm_env.observations` (its table, the one
description of the observation, is shown here):

<observation table>

## Rewards
Per agent, ``w_error * (-relative_error) + w_progress * progress + w_collision * collision``
(defaults 1, 0.05, 1); each term is in ``infos[agent]["reward_<term>"]``. ``progress`` is the speed
along the boundary tangent over ``progress_speed``, clipped to [-1, 1], counted only within
``progress_band`` relative error of the boundary; ``collision`` is -1 when another agent is
closer than ``min_distance``. Off by default: ``error_scale`` (a logarithmic error term),
``separation_distance`` (a collision term that ramps in before ``min_distance``, to
``-separation_weight``) and
``alive_bonus`` (added to every living agent's reward, as MuJoCo's ``healthy_reward``). See
:mod:`swarm_env.rewards`.

## Starting state
As the scenario says: e.g. ``paper_2d_swarm`` starts 25 agents evenly on the radius-0.4 circle,
agent 0 at angle 3 pi / 4. ``start_jitter`` adds seeded Gaussian noise.

## Episode end
An agent farther than ``domain_radius`` from the origin is terminated and leaves ``agents`` in
that step. All agents are truncated after ``max_cycles`` steps (default 1000, t = 10).

## Arguments
``parallel_env(scenario="paper_2d_swarm", render_mode=None, **overrides)``; overrides are the
fields of :class:`swarm_env.config.WorldConfig` (``n_agents``, ``max_cycles``, ``dt``, ``A0``,
``v_max``, ``w_error``, ...). An unknown scenario or keyword raises with the valid ones listed.

## Infos
Every agent's info has the same keys on ``reset()`` and ``step()`` (TorchRL's ``PettingZooWrapper``
builds its info spec from the reset):

| key | type | on reset | after a step |
| --- | --- | --- | --- |
| ``relative_error`` | float | at the start | at the new position |
| ``distance_to_boundary`` | float | at the start | at the new position |
| ``reward_error``, ``reward_progress``, ``reward_collision`` | float | 0.0 | the step's term, unweighted |
| ``speed_clipped`` | bool | False | the command's norm was clipped to ``v_max`` |
| ``failed`` | bool | False | True for an agent a fault removed (not one that left the domain) |

Swarm figures come from ``env.metrics()``.

## Version history
- v3 (swarm_env 0.2.0): the gyres' level set gives the true distance off the blob, where v2
  reported 0 (``gyre_2d-v1``, ``random_gyre_2d-v1``); every other scenario is unchanged.
  ``swarm_env/Boundary-v2`` now raises an error naming this.
- v2 (swarm_env 0.2.0): the ellipse's nearest point is exact (``ellipse_2d-v1``); every other
  scenario is unchanged. ``swarm_env/Boundary-v1`` now raises an error naming this. (The module
  keeps its name, ``boundary_v1``, so that imports of it go on working.)
- v1 (swarm_env 0.2.0): ``observe="paper"`` keeps ``curve_offset`` and ``curve_tangent`` on curve
  targets (``paper_3d_curve-v1``); every other scenario is unchanged. Each scenario's own history
  is in :mod:`swarm_env.versions`; ``swarm_env/Boundary-v0`` now raises an error naming this.
- v0: initial release. Since then, with the same observations, rewards and episodes: infos carry
  the same keys on reset and step, and actions for removed agents are ignored instead of raising.
"""

from __future__ import annotations

import operator
import warnings
from typing import Any

import gymnasium
import numpy as np
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec_wrapper

from swarm_env.config import WorldConfig, first_bad_point
from swarm_env.observations import observation_table
from swarm_env.render import RenderingMixin
from swarm_env.scenarios import make_config
from swarm_env.world import InvalidActionError, World

if __doc__:  # the manual shows the one observation table (python -OO strips docstrings)
    __doc__ = __doc__.replace("<observation table>", observation_table())

RENDER_MODES = ("human", "rgb_array")


class raw_env(RenderingMixin, ParallelEnv):  # noqa: N801 - PettingZoo's naming convention
    """The PettingZoo ``ParallelEnv`` over a one-env :class:`~swarm_env.world.World`.

    See the module docstring for the spaces, rewards and episode rules.
    """

    metadata = {"render_modes": list(RENDER_MODES), "name": "boundary_v1", "is_parallelizable": True, "render_fps": 20}

    def __init__(self, scenario: str = "paper_2d_swarm", render_mode: str | None = None, **overrides: Any) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be one of {RENDER_MODES} or None, got {render_mode!r}")
        self.config = make_config(scenario, **overrides)
        self.world = World(self.config, num_envs=1)
        self.render_mode = render_mode
        self.possible_agents = [f"agent_{i}" for i in range(self.config.n_agents)]
        self._index = {name: i for i, name in enumerate(self.possible_agents)}
        self.agents: list[str] = []
        self._set_agents([])
        obs_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.world.obs_size,), np.float32)
        v = float(self.config.v_max)
        act_space = gymnasium.spaces.Box(-v, v, (self.config.dim,), np.float32)
        self.observation_spaces = {a: obs_space for a in self.possible_agents}
        self.action_spaces = {a: act_space for a in self.possible_agents}
        self.state_space = gymnasium.spaces.Box(-np.inf, np.inf, (self.world.state_size,), np.float32)
        self._renderer = None

    # -------------------------------------------------------------------- spaces and views
    def observation_space(self, agent: str) -> gymnasium.spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> gymnasium.spaces.Box:
        return self.action_spaces[agent]

    @property
    def obs_layout(self) -> dict[str, slice]:
        """Observation name -> slice (see the observation table)."""
        return dict(self.world.layout)

    @property
    def positions(self) -> np.ndarray:
        """World-frame positions of the living agents, ``(len(agents), dim)``, in ``agents`` order."""
        return self.world.positions[0, [self._index[a] for a in self.agents]].copy()

    def state(self) -> np.ndarray:
        return self.world.state()[0]

    def metrics(self) -> dict[str, float]:
        """Swarm figures now: mean and max relative error, coverage, minimum pair distance,
        collisions, living agents (see :meth:`World.metrics`)."""
        return {k: v[0].tolist() if np.ndim(v) > 1 else float(v[0]) for k, v in self.world.metrics().items()}

    # -------------------------------------------------------------------- API
    def reset(self, seed: int | None = None, options: dict | None = None):
        """Start an episode. ``options={"start_positions": array (N, dim)}`` places the agents;
        other keys are ignored with a warning (PettingZoo's checkers pass arbitrary options)."""
        start = _start_option(options, self.config)
        self.world.reset(seed=seed, positions=None if start is None else start[None])
        self._set_agents(list(self.possible_agents))
        obs = self.world.observe()[0]
        return {a: obs[i] for i, a in enumerate(self.agents)}, self._infos(self.agents)

    def _action_array(self, actions: dict) -> np.ndarray:
        """Validate the action dict and scatter it into the world's ``(1, N, dim)`` array."""
        if not isinstance(actions, dict):
            raise InvalidActionError(f"actions must be a dict agent -> action, got {type(actions).__name__}")
        if not self.agents:
            raise InvalidActionError("the episode is over (no living agents): call reset() before step()")
        if len(actions) != len(self.agents) or actions.keys() != self._living:
            unknown = [a for a in actions if a not in self._index]
            if unknown:
                raise InvalidActionError(
                    f"unknown agent(s) {unknown}; agents are {self.possible_agents[0]}..{self.possible_agents[-1]}"
                )
            missing = [a for a in self.agents if a not in actions]
            if missing:
                raise InvalidActionError(f"missing action(s) for living agent(s) {missing}")
            # what is left are actions for agents already removed (the usual loop feeds back the
            # last observations, which include them): ignored, as PettingZoo's aec_to_parallel does
        dim = self.config.dim
        values = [actions[a] for a in self.agents]
        try:
            stacked = np.array(values)
        except (ValueError, TypeError):
            stacked = None
        ok = stacked is not None and stacked.shape == (len(self.agents), dim) and stacked.dtype != bool
        if ok:  # a bool array, or a list holding bools, stacks with numbers into numbers: look for them
            if set(map(type, values)) == {np.ndarray}:
                ok = _BOOL not in set(map(_DTYPE, values))
            else:
                ok = not any(map(_holds_bool, values))
        ok = ok and (np.issubdtype(stacked.dtype, np.floating) or np.issubdtype(stacked.dtype, np.integer))
        if not ok or not np.isfinite(stacked).all():
            for name in self.agents:  # find the culprit and name it
                self.check_action(name, actions[name])
        arr = np.zeros((1, self.config.n_agents, dim))
        arr[0, self._living_idx] = stacked
        return arr

    def check_action(self, agent: str, action: Any) -> None:
        """Raise :class:`InvalidActionError` if ``action`` is not a valid velocity for ``agent``."""
        if agent not in self._index:
            raise InvalidActionError(f"unknown agent {agent!r}; agents are {self.possible_agents[0]}..{self.possible_agents[-1]}")
        if agent not in self._living:
            raise InvalidActionError(f"agent {agent!r} is no longer in the episode; living agents: {self.agents}")
        dim = self.config.dim
        try:
            a = np.asarray(action)
        except Exception as exc:
            raise InvalidActionError(f"action of {agent} must be an array of shape ({dim},): {exc}") from exc
        if a.shape != (dim,):
            raise InvalidActionError(f"action of {agent} must have shape ({dim},), got {a.shape}")
        if a.dtype == bool or not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
            raise InvalidActionError(f"action of {agent} must be real numbers, got dtype {a.dtype}")
        if _holds_bool(action):  # a list with a bool in it converts to numbers: reject it like a bool array
            raise InvalidActionError(f"action of {agent} must be real numbers, not bools, got {action!r}")
        if not np.isfinite(a).all():
            raise InvalidActionError(f"action of {agent} must be finite, got {a.tolist()}")

    def _set_agents(self, agents: list[str]) -> None:
        self.agents = agents
        self._living = set(agents)
        self._living_idx = np.array([self._index[a] for a in agents], dtype=np.int64)

    def step(self, actions: dict):
        arr = self._action_array(actions)
        acting = self.agents
        idx = self._living_idx
        everyone = len(acting) == self.config.n_agents
        result = self.world.step(arr)
        obs = self.world.observe()[0]
        truncated = bool(result.truncated[0])
        observations = dict(zip(acting, obs if everyone else obs[idx]))
        rewards = dict(zip(acting, result.rewards[0, idx].tolist()))
        removed = result.terminated[0, idx]
        if removed.any():
            terminations = dict(zip(acting, removed.tolist()))
        else:
            terminations = dict.fromkeys(acting, False)
        truncations = dict.fromkeys(acting, truncated)
        infos = self._infos(acting, result)
        if removed.any():
            failed = result.failed[0]
            for a in acting:
                if terminations[a]:
                    infos[a]["failed"] = bool(failed[self._index[a]])
        if truncated:
            self._set_agents([])
        elif removed.any():
            self._set_agents([a for a in acting if not terminations[a]])
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terminations, truncations, infos

    def _infos(self, agents: list[str], result=None) -> dict[str, dict]:
        """Per-agent infos with the same keys on reset and step (TorchRL's ``PettingZooWrapper``
        builds its info spec from ``reset()``'s): ``relative_error``, ``distance_to_boundary``,
        ``reward_error``, ``reward_progress``, ``reward_collision`` (the unweighted terms, 0.0 on
        reset), ``speed_clipped`` and ``failed`` (False on reset; ``failed`` is set by ``step``)."""
        s = self.world.sensing
        idx = self._index_of(agents)
        err = s.relative_error[0, idx].tolist()
        dist = s.sample.distance[0, idx].tolist()
        if result is None:
            return {
                a: {
                    "relative_error": r,
                    "distance_to_boundary": d,
                    "reward_error": 0.0,
                    "reward_progress": 0.0,
                    "reward_collision": 0.0,
                    "speed_clipped": False,
                    "failed": False,
                }
                for a, r, d in zip(agents, err, dist)
            }
        terms = result.terms
        return {
            a: {
                "relative_error": r,
                "distance_to_boundary": d,
                "reward_error": te,
                "reward_progress": tp,
                "reward_collision": tc,
                "speed_clipped": c,
                "failed": False,  # set below for the agents a fault removed
            }
            for a, r, d, te, tp, tc, c in zip(
                agents,
                err,
                dist,
                terms["error"][0, idx].tolist(),
                terms["progress"][0, idx].tolist(),
                terms["collision"][0, idx].tolist(),
                result.speed_clipped[0, idx].tolist(),
            )
        }

    def _index_of(self, agents: list[str]) -> np.ndarray:
        if agents is self.agents:
            return self._living_idx
        return np.array([self._index[a] for a in agents], dtype=np.int64)



_BOOL, _DTYPE = np.dtype(bool), operator.attrgetter("dtype")


def _holds_bool(action: Any) -> bool:
    """True if ``action`` is a bool array, or a list or tuple holding a bool (which numpy would
    silently turn into 0 or 1)."""
    if isinstance(action, np.ndarray):
        return action.dtype == np.bool_
    if isinstance(action, (list, tuple)):
        return any(isinstance(x, (bool, np.bool_)) or _holds_bool(x) for x in action)
    return False


def _start_option(options: dict | None, config: WorldConfig) -> np.ndarray | None:
    """The validated ``start_positions`` reset option, or None."""
    if options is None:
        return None
    if not isinstance(options, dict):
        raise ValueError(f"options must be None or a dict, got {options!r} ({type(options).__name__})")
    unknown = sorted((k for k in options if k != "start_positions"), key=str)
    if unknown:
        warnings.warn(f"reset() ignores unknown option(s) {unknown}; known: ['start_positions']", stacklevel=3)
    if "start_positions" not in options:
        return None
    n, dim, radius = config.n_agents, config.dim, config.domain_radius
    try:
        start = np.asarray(options["start_positions"], dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"options['start_positions'] must be numbers of shape ({n}, {dim}): {exc}") from exc
    if start.shape != (n, dim):
        raise ValueError(f"options['start_positions'] must be an array of shape ({n}, {dim}), got shape {start.shape}")
    bad = first_bad_point(start, radius)
    if bad is not None:
        (i,), why = bad
        if why == "not finite":
            raise ValueError(f"options['start_positions'] must be finite; row {i} (agent {i}) is {start[i].tolist()}")
        raise ValueError(
            f"options['start_positions'] must lie within domain_radius ({radius!r}) of the origin; row {i} is at "
            f"distance {np.linalg.norm(start[i]):.6g}, so agent {i} would be terminated on the first step"
        )
    return start


def parallel_env(scenario: str = "paper_2d_swarm", render_mode: str | None = None, **overrides: Any) -> raw_env:
    """The ``ParallelEnv`` of ``scenario`` (see the module docstring)."""
    return raw_env(scenario, render_mode=render_mode, **overrides)


class _CheckedAEC(parallel_to_aec_wrapper):
    """PettingZoo's parallel-to-AEC wrapper, checking each action as it arrives so a bad one is
    rejected at the agent that sent it, before the wrapper stores anything.

    A done agent's last turn (PettingZoo's "dead step") takes ``None``; any other action there is
    ignored, as the parallel env ignores actions for removed agents: TorchRL's
    ``PettingZooWrapper`` sends the policy's action for whichever agent is selected."""

    def step(self, action):
        if not hasattr(self, "agent_selection"):
            raise InvalidActionError("step() before reset(): call reset() before step()")
        agent = self.agent_selection
        if self.terminations.get(agent, False) or self.truncations.get(agent, False):
            action = None
        else:
            self.env.check_action(agent, action)
        super().step(action)


def env(scenario: str = "paper_2d_swarm", render_mode: str | None = None, **overrides: Any):
    """The AEC version: PettingZoo's ``parallel_to_aec`` conversion, with actions checked on arrival."""
    return _CheckedAEC(raw_env(scenario, render_mode=render_mode, **overrides))
