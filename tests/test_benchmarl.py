"""The BenchMARL task family (agents/benchmarl_tasks) and backend (agents/benchmarl_train): every
scenario's task through TorchRL's spec check, BenchMARL's own Experiment API, and
``swarm-env train --backend benchmarl`` for a few iterations, checkpointed, restored and acting.

Skipped when BenchMARL is not installed (``pip install -e ".[benchmarl]"``, then
``pip install --no-deps "benchmarl>=1.5.2,<1.6"``).
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

pytest.importorskip("benchmarl")

from benchmarl.experiment import Experiment  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import swarm_env  # noqa: E402
from agents import benchmarl_train  # noqa: E402
from agents.backends import make_any_policy  # noqa: E402
from agents.benchmarl_tasks import CONF_DIR, SwarmEnvTask, check_task_config, task_for  # noqa: E402
from agents.runs import evaluate_held_out  # noqa: E402
from swarm_cli import main as cli  # noqa: E402
from swarm_env import World, make_config  # noqa: E402

# a few iterations of a few frames: 4 worlds x 10 steps a batch, episodes of 20 steps
TINY = ["--total-steps", "2000", "--num-envs", "4", "--hp", "steps_per_batch=10", "--hp", "n_minibatch_iters=2",
        "-o", "max_cycles=20", "--eval-episodes", "2"]


def test_one_task_per_scenario_each_with_its_yaml():
    assert [t.name.lower() for t in SwarmEnvTask] == swarm_env.list_scenarios()
    assert sorted(p.stem for p in CONF_DIR.glob("*.yaml")) == sorted(swarm_env.list_scenarios())


@pytest.mark.parametrize("scenario", swarm_env.list_scenarios())
def test_every_task_loads_from_yaml_and_its_env_checks_out(scenario):
    task = task_for(scenario).get_from_yaml()
    assert task.config["max_steps"] == 300 and task.config["overrides"]["start_jitter"] == 0.2
    env = task.get_env_fun(num_envs=2, continuous_actions=True, seed=0, device="cpu")()
    check_env_specs(env, seed=0)
    assert env.batch_size == (2,) and task.max_steps(env) == 300 == env.config.max_cycles
    assert list(task.group_map(env)) == ["agents"]
    assert set(task.observation_spec(env)["agents"].keys()) == {"observation"}
    assert list(task.state_spec(env).keys()) == ["state"]
    assert task.action_spec(env)["agents", "action"].shape == (env.n_agents, env.config.dim)


@pytest.mark.parametrize(
    "change,match",
    [
        ({"frame": "polar"}, "frame must be one of"),
        ({"action_scale": 0.0}, "action_scale"),
        ({"overrides": {"w_eror": 1.0}}, "unknown keyword"),
        ({"overrides": {"max_cycles": 5}}, "max_steps"),
        ({"colour": "red"}, r"unknown: \['colour'\]"),
    ],
)
def test_a_bad_task_config_is_refused_by_name(change, match):
    config = {**SwarmEnvTask.PAPER_2D_SWARM.get_from_yaml().config, **change}
    with pytest.raises((ValueError, TypeError), match=match):
        SwarmEnvTask.PAPER_2D_SWARM.get_task(config)
    with pytest.raises(ValueError, match=r"missing: \['frame'\]"):
        check_task_config("paper_2d_swarm", {k: v for k, v in config.items() if k != "frame"})
    with pytest.raises(ValueError, match="continuous actions only"):
        SwarmEnvTask.PAPER_2D_SWARM.get_from_yaml().get_env_fun(2, False, 0, "cpu")


@pytest.fixture(scope="module")
def mappo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "mappo"
    assert cli(["train", "--backend", "benchmarl", "--algo", "mappo", "--out", str(out), *TINY]) == 0
    return out


def test_train_writes_a_run_directory(mappo_run):
    config = json.loads((mappo_run / "config.json").read_text())
    assert config["backend"] == "benchmarl" and config["algo"] == "mappo"
    done = config["finished"]
    assert done["iterations"] == config["iterations"] == 2 and done["steps"] == 2 * 40 * 25
    assert (mappo_run / done["checkpoint"]).is_file()
    rows = list(csv.DictReader(open(mappo_run / "evaluations.csv")))
    assert len(rows) == 1 and float(rows[0]["reward"]) == pytest.approx(done["final_evaluation"]["reward"])
    assert config["versions"]["benchmarl"].startswith("1.5")


def test_restored_policy_acts_as_the_trained_one(mappo_run):
    """The checkpoint, restored by BenchMARL's Experiment.reload_from_file, gives back the trained
    policy: its held-out evaluation is the one recorded at the end of training, number for number."""
    config = json.loads((mappo_run / "config.json").read_text())
    policy = benchmarl_train.load_benchmarl_policy(mappo_run)
    again = evaluate_held_out(policy, config)
    assert again == pytest.approx(config["finished"]["final_evaluation"], nan_ok=True)
    world = World(make_config("paper_2d_swarm", **config["task"]["overrides"]), 3)
    world.reset(seed=1)
    v = policy.act_batch(world.observe())
    assert v.shape == (3, 25, 2) and np.isfinite(v).all() and np.abs(v).max() > 0


def test_experiment_resumes_from_the_checkpoint(mappo_run):
    config = json.loads((mappo_run / "config.json").read_text())
    ckpt = mappo_run / config["finished"]["checkpoint"]
    exp = Experiment.reload_from_file(str(ckpt), experiment_patch={"loggers": [], "max_n_iters": 3})
    assert exp.n_iters_performed == 2
    exp.run()
    assert exp.n_iters_performed == 3


def test_eval_runs_benchmarl_beside_snake(mappo_run, tmp_path, capsys):
    assert make_any_policy(f"benchmarl:{mappo_run}", World(make_config("paper_2d_swarm"), 1)).act_batch is not None
    out = tmp_path / "eval"
    code = cli(["eval", "--policies", f"snake,benchmarl:{mappo_run}", "--episodes", "2", "--steps", "20",
                "--no-plots", "--out", str(out)])
    assert code == 0
    table = capsys.readouterr().out
    assert "snake" in table and "benchmarl" in table


@pytest.mark.parametrize("algo", ["ippo", "masac"])
def test_train_the_other_algorithms(algo, tmp_path):
    out = tmp_path / algo
    assert cli(["train", "--backend", "benchmarl", "--algo", algo, "--out", str(out), *TINY]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["finished"]["iterations"] == 2
    v = benchmarl_train.load_benchmarl_policy(out).act_batch(np.zeros((1, 25, World(make_config("paper_2d_swarm")).obs_size)))
    assert v.shape == (1, 25, 2) and (v == 0).all()  # removed agents (zero observations) stand still


def test_bad_command_lines_exit_before_anything_is_written(tmp_path, capsys):
    out = tmp_path / "never"
    for extra, match in [(["--algo", "qmix"], "invalid choice"), (["--hp", "lr2=1"], "unknown experiment setting"),
                         (["-o", "w_eror=1"], "unknown keyword")]:
        with pytest.raises(SystemExit):
            cli(["train", "--backend", "benchmarl", "--out", str(out), *extra])
        assert match in capsys.readouterr().err
    assert not out.exists()
