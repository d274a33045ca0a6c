"""# The native TorchRL env (``swarm_env.torchrl_env``)

| | |
| --- | --- |
| Import | ``swarm_env.torchrl_env("paper_2d_swarm", num_envs=64)`` or ``BoundaryTorchRLEnv(...)`` |
| Needs | ``pip install -e ".[benchmarl]"`` (TorchRL, tensordict) |
| Batch size | ``[E]``: one batched :class:`~swarm_env.world.World` of ``E`` envs, stepped at once |
| Agent group | ``"agents"``: all ``N`` agents, parameter sharing or not is the policy's choice |
| Action | ``("agents", "action")`` ``(E, N, dim)`` float32 |
| Observation | ``("agents", "observation")`` ``(E, N, D)`` float32, ``("agents", "mask")`` ``(E, N)`` bool |
| State | ``"state"`` ``(E, N * (dim + 1) + 1)`` float32, for centralised critics (MAPPO, MASAC) |
| Reward, done | ``("agents", "reward" / "done" / "terminated" / "truncated")`` ``(E, N, 1)``; ``"done"`` ... ``(E, 1)`` |

A TorchRL :class:`~torchrl.envs.EnvBase` over the batched world itself: one step of the env is one
:meth:`World.step` of all ``E`` envs, its arrays turned into one TensorDict, the way
``torchrl.envs.libs.vmas.VmasEnv`` serves VMAS. It is not ``E`` PettingZoo envs in a
``SerialEnv``, and needs no PettingZoo wrapper.

## Action space
``frame="world"``, ``action_scale=None`` (defaults): as in :mod:`swarm_env.boundary_v1`, the
agent's velocity in the world frame, ``Bounded(-v_max, v_max)``, its norm clipped to ``v_max``.
A number for ``action_scale``: as in :mod:`swarm_env.vector`, ``Bounded(-1, 1)`` scaled by it
(a Gaussian or tanh-normal policy works best with actions of order one); ``frame="gradient"``
(2D, needs ``action_scale``) expresses observation and action in the agent's own frame
``(n, t)`` (see :mod:`swarm_env.vector`). NaN or inf in a living agent's action raises
:class:`~swarm_env.world.InvalidActionError` naming the env and agent, the world unchanged; a
removed agent's action is ignored.

## Observation
``("agents", "observation")`` is the world's observation (:mod:`swarm_env.observations`, named by
``env.obs_layout``), or its gradient frame. ``("agents", "mask")`` is True for agents still in
the episode; a removed agent's observation is all zero. ``"state"`` is :meth:`World.state`:
positions (zero for removed agents), alive flags and time.

## Rewards
Per agent, as in the other adapters (:mod:`swarm_env.rewards`); zero for an agent removed in an
earlier step.

## Episode end and resets
| key | shape | True when |
| --- | --- | --- |
| ``("agents", "terminated")`` | ``(E, N, 1)`` | the agent has left the domain or failed (stays True until the reset) |
| ``("agents", "truncated")`` | ``(E, N, 1)`` | the env reached ``max_cycles`` |
| ``("agents", "done")`` | ``(E, N, 1)`` | either |
| ``"terminated"``, ``"truncated"``, ``"done"`` | ``(E, 1)`` | every agent is terminated; ``max_cycles``; either |

The env does not reset itself. TorchRL does it, the usual way: ``reset(td)`` with ``"_reset"``
``(E, 1)`` (or ``("agents", "_reset")``) resets only the flagged envs, and keeps the others as they
are; ``step_and_maybe_reset``, ``rollout`` and the collectors do that for the envs that are done.

## Seeding
``set_seed(s)`` reseeds the world's generator at once (start jitter, random fields, faults); the
same seed and actions give the same episodes.

## Arguments
``torchrl_env(scenario="paper_2d_swarm", num_envs=8, device="cpu", *, frame="world",
action_scale=None, **overrides)``; ``overrides`` are fields of
:class:`~swarm_env.config.WorldConfig`. Unknown scenarios or keywords raise with the valid ones
listed. The world computes with numpy on the CPU; ``device`` is where the TensorDicts live.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from swarm_env.config import WorldConfig
from swarm_env.frames import FRAMES, LOCAL_FRAMES, decode_action, encode_observation, frame_layout
from swarm_env.scenarios import make_config
from swarm_env.world import World

GROUP = "agents"


class BoundaryTorchRLEnv(EnvBase):
    """A TorchRL ``EnvBase`` over a batched :class:`~swarm_env.world.World`; see the module
    docstring.

    Args:
        scenario: a scenario name (``swarm_env.list_scenarios()``) or a ready ``WorldConfig``.
        num_envs: ``E``, the batch size.
        device: where the TensorDicts live (the world itself runs on the CPU).
        frame: ``"world"`` or ``"gradient"`` (2D, with ``action_scale``).
        action_scale: None for velocity actions in ``[-v_max, v_max]``; a positive number for
            actions in ``[-1, 1]`` scaled to that speed.
        **overrides: fields of :class:`~swarm_env.config.WorldConfig`.
    """

    batch_locked = True

    def __init__(
        self,
        scenario: str | WorldConfig = "paper_2d_swarm",
        num_envs: int = 8,
        device: str | torch.device = "cpu",
        *,
        frame: str = "world",
        action_scale: float | None = None,
        **overrides: Any,
    ) -> None:
        if frame not in FRAMES:
            raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
        if action_scale is not None and not (
            isinstance(action_scale, (int, float)) and not isinstance(action_scale, bool)
            and np.isfinite(action_scale) and action_scale > 0
        ):
            raise ValueError(f"action_scale must be None or a positive number, got {action_scale!r}")
        if frame in LOCAL_FRAMES and action_scale is None:
            raise ValueError("frame 'gradient' needs an action_scale (its actions are in [-1, 1]), e.g. 8.0")
        config = make_config(scenario, **overrides)
        if frame in LOCAL_FRAMES and config.dim != 2:
            raise ValueError(f"frame 'gradient' needs a 2D scenario, {config.name!r} has dim={config.dim}")
        world = World(config, num_envs=num_envs)  # checks num_envs
        super().__init__(device=device, batch_size=torch.Size([world.num_envs]))
        self.config = config
        self.world = world
        self.frame = frame
        self.action_scale = None if action_scale is None else float(action_scale)
        self.n_agents = config.n_agents
        self.obs_layout = frame_layout(world.layout, frame)
        self._normal: np.ndarray | None = None
        self._make_specs()

    # ------------------------------------------------------------------ specs
    def _make_specs(self) -> None:
        e, n, dim = self.world.num_envs, self.n_agents, self.config.dim
        obs_size = max(s.stop for s in self.obs_layout.values())
        dev = self.device
        bound = float(self.config.v_max) if self.action_scale is None else 1.0
        flag = lambda *shape: Categorical(n=2, shape=torch.Size(shape), dtype=torch.bool, device=dev)  # noqa: E731
        self.observation_spec = Composite(
            {
                GROUP: Composite(
                    {
                        "observation": Unbounded((e, n, obs_size), dtype=torch.float32, device=dev),
                        "mask": flag(e, n),
                    },
                    shape=(e, n),
                ),
                "state": Unbounded((e, self.world.state_size), dtype=torch.float32, device=dev),
            },
            shape=(e,),
        )
        self.action_spec = Composite(
            {GROUP: Composite({"action": Bounded(-bound, bound, (e, n, dim), dtype=torch.float32, device=dev)}, shape=(e, n))},
            shape=(e,),
        )
        self.reward_spec = Composite(
            {GROUP: Composite({"reward": Unbounded((e, n, 1), dtype=torch.float32, device=dev)}, shape=(e, n))},
            shape=(e,),
        )
        self.done_spec = Composite(
            {
                "done": flag(e, 1),
                "terminated": flag(e, 1),
                "truncated": flag(e, 1),
                GROUP: Composite(
                    {"done": flag(e, n, 1), "terminated": flag(e, n, 1), "truncated": flag(e, n, 1)}, shape=(e, n)
                ),
            },
            shape=(e,),
        )

    @property
    def group_map(self) -> dict[str, list[str]]:
        """BenchMARL's and TorchRL's group map: the one group ``"agents"``, agent names as in the
        PettingZoo env."""
        return {GROUP: [f"agent_{i}" for i in range(self.n_agents)]}

    # ------------------------------------------------------------------ conversions
    def _tensor(self, array: np.ndarray) -> torch.Tensor:
        t = torch.from_numpy(array)
        return t if self.device is None or self.device.type == "cpu" else t.to(self.device)

    def _observation(self) -> torch.Tensor:
        obs, self._normal = encode_observation(self.world.observe(), self.world.layout, self.frame, self.world.alive)
        return self._tensor(np.ascontiguousarray(obs, dtype=np.float32))

    def _velocity(self, action: torch.Tensor) -> np.ndarray:
        # a numpy view, converted by numpy: a torch op here would start torch's thread pool, which
        # on a busy machine costs more than the world's step
        a = action.detach().cpu().numpy()
        if self.action_scale is None:
            return a
        return decode_action(a, self._normal, self.action_scale)

    # ------------------------------------------------------------------ EnvBase
    def _set_seed(self, seed: int | None) -> None:
        self.world.reset(seed=seed, envs=np.zeros(0, dtype=np.int64))  # reseeds, resets nothing

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        envs = None
        if tensordict is not None:
            flags = tensordict.get("_reset", None)
            if flags is None:
                flags = tensordict.get((GROUP, "_reset"), None)
                flags = None if flags is None else flags.reshape(flags.shape[0], -1).any(-1)
            if flags is not None:
                envs = flags.reshape(-1).cpu().numpy()
        self.world.reset(envs=envs)
        e, n = self.world.num_envs, self.n_agents
        alive = self.world.alive
        # a just-reset env has no done flags; an env not reset keeps its agents' (removed ones stay
        # terminated), as TorchRL leaves untouched the envs a partial reset does not name
        terminated = self._tensor(~alive)[..., None]
        no = torch.zeros((e, 1), dtype=torch.bool, device=self.device)
        return TensorDict(
            {
                GROUP: TensorDict(
                    {
                        "observation": self._observation(),
                        "mask": self._tensor(alive.copy()),
                        "done": terminated.clone(),
                        "terminated": terminated,
                        "truncated": torch.zeros((e, n, 1), dtype=torch.bool, device=self.device),
                    },
                    batch_size=(e, n),
                ),
                "state": self._tensor(self.world.state()),
                "done": no.clone(),
                "terminated": no.clone(),
                "truncated": no,
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        was_alive = self.world.alive.copy()
        result = self.world.step(self._velocity(tensordict.get((GROUP, "action"))))
        alive = self.world.alive
        e, n = self.world.num_envs, self.n_agents
        obs = self._observation()
        reward = np.where(was_alive, result.rewards, 0.0).astype(np.float32)[..., None]
        agent_term = ~alive
        truncated = result.truncated
        env_term = ~alive.any(axis=1)
        agent_trunc = np.broadcast_to(truncated[:, None], (e, n))
        return TensorDict(
            {
                GROUP: TensorDict(
                    {
                        "observation": obs,
                        "mask": self._tensor(alive.copy()),
                        "reward": self._tensor(reward),
                        "done": self._tensor((agent_term | agent_trunc)[..., None]),
                        "terminated": self._tensor(agent_term[..., None]),
                        "truncated": self._tensor(agent_trunc[..., None].copy()),
                    },
                    batch_size=(e, n),
                ),
                "state": self._tensor(self.world.state()),
                "done": self._tensor((env_term | truncated)[:, None]),
                "terminated": self._tensor(env_term[:, None]),
                "truncated": self._tensor(truncated[:, None].copy()),
            },
            batch_size=self.batch_size,
            device=self.device,
        )

    # ------------------------------------------------------------------ views
    def metrics(self) -> dict[str, np.ndarray]:
        """The world's swarm metrics now, each ``(E,)`` (see :meth:`World.metrics`)."""
        return self.world.metrics()

    def __repr__(self) -> str:
        return (
            f"BoundaryTorchRLEnv({self.config.name!r}, num_envs={self.world.num_envs}, agents={self.n_agents}, "
            f"frame={self.frame!r}, action_scale={self.action_scale}, device={self.device})"
        )
