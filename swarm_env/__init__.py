"""swarm_env: multi-agent boundary tracking after Triandaf & Schwartz (2005).

``import swarm_env`` registers ``swarm_env/Boundary-v1`` with PettingZoo's registries (parallel
and AEC) and ``swarm_env/BoundaryCentral-v1`` with Gymnasium's.
"""

from __future__ import annotations

import gymnasium
import pettingzoo

from swarm_env.boundary_v1 import env, parallel_env, raw_env
from swarm_env.scenario import Scenario
from swarm_env.scenarios import list_scenarios, make_config, register_scenario
from swarm_env.world import InvalidActionError, World

__version__ = "0.2.0"

__all__ = [
    "InvalidActionError",
    "Scenario",
    "World",
    "env",
    "list_scenarios",
    "make_config",
    "parallel_env",
    "raw_env",
    "register_scenario",
    "torchrl_env",
    "vector_env",
]


def vector_env(scenario: str = "paper_2d_swarm", num_envs: int = 8, **overrides):
    """An SB3 ``VecEnv`` with one slot per (env, agent) pair (see :mod:`swarm_env.vector`)."""
    from swarm_env.vector import BoundaryVecEnv

    return BoundaryVecEnv(scenario, num_envs=num_envs, **overrides)


def torchrl_env(scenario: str = "paper_2d_swarm", num_envs: int = 8, device: str = "cpu", **overrides):
    """A TorchRL ``EnvBase`` of batch size ``[num_envs]`` over the batched world, one agent group
    ``"agents"`` (see :mod:`swarm_env.torchrl_batched`; needs TorchRL: ``pip install -e ".[benchmarl]"``)."""
    try:
        from swarm_env.torchrl_batched import BoundaryTorchRLEnv
    except ImportError as exc:
        raise ImportError(
            f"swarm_env.torchrl_env needs TorchRL and tensordict ({exc}); install them with "
            'pip install -e ".[benchmarl]" (torch==2.13.0 first, see docs/guides/frameworks.md)'
        ) from exc
    return BoundaryTorchRLEnv(scenario, num_envs=num_envs, device=device, **overrides)


def _register() -> None:
    from swarm_env import versions

    current = {
        ("parallel", versions.ENV_ID): "swarm_env.boundary_v1:parallel_env",
        ("aec", versions.ENV_ID): "swarm_env.boundary_v1:env",
        ("parallel", "swarm_env/Boundary-v0"): "swarm_env.versions:retired_boundary_v0",
        ("aec", "swarm_env/Boundary-v0"): "swarm_env.versions:retired_boundary_v0",
        ("parallel", "swarm_env/Boundary-v1"): "swarm_env.versions:retired_boundary_v1",
        ("aec", "swarm_env/Boundary-v1"): "swarm_env.versions:retired_boundary_v1",
        ("parallel", "swarm_env/Boundary-v2"): "swarm_env.versions:retired_boundary_v2",
        ("aec", "swarm_env/Boundary-v2"): "swarm_env.versions:retired_boundary_v2",
    }
    registries = {"parallel": pettingzoo.parallel_registry, "aec": pettingzoo.aec_registry}
    for (api, env_id), entry_point in current.items():
        if env_id not in registries[api]:
            pettingzoo.register(api, env_id, entry_point=entry_point)
    for env_id, entry_point in (
        (versions.CENTRAL_ENV_ID, "swarm_env.central:CentralEnv"),
        ("swarm_env/BoundaryCentral-v0", "swarm_env.versions:retired_central_v0"),
        ("swarm_env/BoundaryCentral-v1", "swarm_env.versions:retired_central_v1"),
        ("swarm_env/BoundaryCentral-v2", "swarm_env.versions:retired_central_v2"),
    ):
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


_register()
