"""# The swarm_env task family for BenchMARL

| | |
| --- | --- |
| Import | ``from agents.benchmarl_tasks import SwarmEnvTask`` |
| Needs | ``pip install -e ".[benchmarl]"`` then ``pip install --no-deps "benchmarl>=1.5.2,<1.6"`` |
| Tasks | one per scenario: ``SwarmEnvTask.PAPER_2D_SWARM``, ... (``swarm_env.list_scenarios()``) |
| Env | :class:`swarm_env.torchrl_batched.BoundaryTorchRLEnv`, batched (no ``SerialEnv``) |
| Group | ``"agents"``: observation ``(N, D)``, action ``(N, dim)`` continuous; global ``state`` |
| Config | :class:`TaskConfig` (below), defaults in ``conf/task/swarm_env/<scenario>.yaml`` |

Built the way BenchMARL's own families (``benchmarl/environments/vmas``) are: a
:class:`~benchmarl.environments.TaskClass` that makes the env and reports its specs, an enum of
tasks, a config dataclass and one YAML file of defaults per task. BenchMARL looks its built-in
families up in its own package, so this one loads its YAML from beside this file::

    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig
    from agents.benchmarl_tasks import SwarmEnvTask

    task = SwarmEnvTask.PAPER_2D_SWARM.get_from_yaml()   # or .get_task({...}) with a full config
    experiment = Experiment(task=task, algorithm_config=MappoConfig.get_from_yaml(),
                            model_config=MlpConfig.get_from_yaml(), seed=0,
                            config=ExperimentConfig.get_from_yaml())
    experiment.run()

## Task config
| field | meaning | default (YAML) |
| --- | --- | --- |
| ``max_steps`` | episode length (the world's ``max_cycles``) and BenchMARL's evaluation horizon | 300 |
| ``frame`` | ``"gradient"`` (2D) or ``"world"``, see :mod:`swarm_env.vector` | gradient in 2D, world in 3D |
| ``action_scale`` | actions in ``[-1, 1]`` times this speed; null for raw velocities in ``[-v_max, v_max]`` | 8.0 |
| ``overrides`` | fields of :class:`~swarm_env.config.WorldConfig` | the SB3 harness's training overrides |

The defaults are the SB3 harness's (:mod:`agents.train`), so the backends train on the same task.
A removed agent is masked (``("agents", "mask")``), gets zero reward and observation, and stays
``terminated``, so GAE does not bootstrap through it; the mask is not a model input.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import MISSING, dataclass, fields
from pathlib import Path
from typing import Any

from benchmarl.environments.common import Task, TaskClass
from benchmarl.utils import _read_yaml_config
from torchrl.data import Composite
from torchrl.envs import EnvBase

import swarm_env
from swarm_env.torchrl_batched import GROUP, BoundaryTorchRLEnv

CONF_DIR = Path(__file__).parent / "conf" / "task" / "swarm_env"


@dataclass
class TaskConfig:
    """The config of every swarm_env task (see the module table); one YAML file per scenario."""

    max_steps: int = MISSING
    frame: str = MISSING
    action_scale: float | None = MISSING
    overrides: dict = MISSING


def check_task_config(name: str, config: dict[str, Any]) -> dict[str, Any]:
    """``config`` as a complete, valid task config of scenario ``name``, or a ``ValueError`` naming
    the field that is wrong and what was expected."""
    expected = [f.name for f in fields(TaskConfig)]
    unknown = sorted(set(config) - set(expected))
    missing = [k for k in expected if k not in config]
    if unknown or missing:
        raise ValueError(
            f"swarm_env task {name!r}: config fields must be exactly {expected}; "
            f"unknown: {unknown}, missing: {missing}"
        )
    if not isinstance(config["overrides"], dict):
        raise ValueError(f"swarm_env task {name!r}: overrides must be a mapping of WorldConfig fields, got {config['overrides']!r}")
    if "max_cycles" in config["overrides"]:
        raise ValueError(f"swarm_env task {name!r}: set the episode length by max_steps, not overrides.max_cycles")
    # building the env once validates the scenario, frame, action scale, overrides and max_steps
    BoundaryTorchRLEnv(
        name, num_envs=1, frame=config["frame"], action_scale=config["action_scale"],
        max_cycles=config["max_steps"], **config["overrides"],
    )
    return dict(TaskConfig(**config).__dict__)


class SwarmEnvClass(TaskClass):
    """BenchMARL's view of one swarm_env scenario."""

    def get_env_fun(
        self, num_envs: int, continuous_actions: bool, seed: int | None, device: Any
    ) -> Callable[[], EnvBase]:
        if not continuous_actions:
            raise ValueError("swarm_env tasks have continuous actions only (prefer_continuous_actions=True)")
        config = copy.deepcopy(self.config)
        scenario = self.name.lower()

        def make() -> EnvBase:
            env = BoundaryTorchRLEnv(
                scenario, num_envs=num_envs, device=device, frame=config["frame"],
                action_scale=config["action_scale"], max_cycles=config["max_steps"], **config["overrides"],
            )
            if seed is not None:
                env.set_seed(seed)
            return env

        return make

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def has_render(self, env: EnvBase) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        return int(self.config["max_steps"])

    def group_map(self, env: EnvBase) -> dict[str, list[str]]:
        return env.group_map if hasattr(env, "group_map") else env.base_env.group_map

    def observation_spec(self, env: EnvBase) -> Composite:
        spec = env.full_observation_spec_unbatched.clone()
        del spec["state"]  # the state is the critic's (state_spec), not an agent's input
        del spec[(GROUP, "mask")]  # a flag, not a feature: BenchMARL's models take every group key
        return spec

    def info_spec(self, env: EnvBase) -> Composite | None:
        return None

    def state_spec(self, env: EnvBase) -> Composite | None:
        return Composite({"state": env.full_observation_spec_unbatched["state"].clone()})

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    def action_mask_spec(self, env: EnvBase) -> Composite | None:
        return None

    @staticmethod
    def env_name() -> str:
        return "swarm_env"


class SwarmEnvTask(Task):
    """One BenchMARL task per swarm_env scenario (``swarm_env.list_scenarios()``)."""

    PAPER_2D_SINGLE = None
    PAPER_2D_SPARSING = None
    PAPER_2D_EXPANDING = None
    PAPER_2D_SWARM = None
    PAPER_2D_TIME_VARYING = None
    PAPER_3D_SURFACE = None
    PAPER_3D_CURVE = None
    PAPER_3D_TIME_VARYING = None
    PAPER_2D_SWARM_NOISY = None
    PAPER_2D_SWARM_FAILURES = None
    PAPER_2D_SWARM_LOSSY = None
    PAPER_2D_SWARM_LAG = None
    RANDOM_FIELD_2D = None
    PAPER_3D_DEFORMING = None
    ELLIPSE_2D = None
    GYRE_2D = None
    RANDOM_GYRE_2D = None
    SPLIT_MERGE_2D = None

    @staticmethod
    def associated_class() -> type[TaskClass]:
        return SwarmEnvClass

    def get_task(self, config: dict[str, Any] | None = None) -> TaskClass:
        """The task with ``config`` (checked: every field of :class:`TaskConfig`), or its YAML
        defaults when ``config`` is None."""
        if config is None:
            return self.get_from_yaml()
        return SwarmEnvClass(name=self.name, config=check_task_config(self.name.lower(), dict(config)))

    def get_from_yaml(self, path: str | None = None) -> TaskClass:
        """The task with the config of ``path``, by default ``conf/task/swarm_env/<scenario>.yaml``
        beside this module (BenchMARL's own loader looks in its package only)."""
        file = Path(path) if path is not None else CONF_DIR / f"{self.name.lower()}.yaml"
        return self.get_task(_read_yaml_config(str(file)))


def task_for(scenario: str) -> SwarmEnvTask:
    """The task of ``scenario``; a ``ValueError`` lists the valid ones."""
    if scenario not in swarm_env.list_scenarios():
        raise ValueError(f"unknown scenario {scenario!r}; valid: {', '.join(swarm_env.list_scenarios())}")
    return SwarmEnvTask[scenario.upper()]
