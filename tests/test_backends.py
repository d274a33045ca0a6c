"""The backend registry (agents/backends.py) and what the backends share (agents/runs.py): one
interface for SB3, RLlib and BenchMARL, one run config read back from any backend's config.json,
one held-out protocol and one best-checkpoint rule."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents import runs
from agents import train as train_mod
from agents.backends import BACKENDS, PREFIXES, backend, policy_spec_problem, train_main
from agents.policies import load_policy
from swarm_env import World, make_config


def test_registry_maps_prefixes_to_backends():
    assert list(BACKENDS) == ["sb3", "rllib", "benchmarl"]
    assert PREFIXES["ppo"] is PREFIXES["sac"] is backend("sb3")
    assert PREFIXES["rllib"].module == "agents.rllib_train" and PREFIXES["benchmarl"].module == "agents.benchmarl_train"
    for b in BACKENDS.values():  # each module has the interface (importing it loads no framework)
        mod = b.implementation()
        assert all(callable(getattr(mod, f)) for f in ("build_config", "run", "load", "main")), b.name
    with pytest.raises(ValueError, match="unknown backend"):
        backend("tf-agents")
    assert "no config.json" in policy_spec_problem("benchmarl:/nonexistent")
    assert "rllib:DIR" in policy_spec_problem("bogus")


def test_train_main_refuses_an_unknown_backend(capsys):
    with pytest.raises(SystemExit) as exc:
        train_main(["--backend", "tf-agents"])
    assert exc.value.code == 2 and "argument --backend" in capsys.readouterr().err


def test_sb3_backend_trains_a_config_and_loads_it(tmp_path):
    config = train_mod.build_config(
        "paper_2d_swarm", "ppo", 320, 1, 0, {"n_agents": 5}, {"n_steps": 16, "batch_size": 80}, None, 160, 1, 10**9, 1, 5
    )
    sb3 = backend("sb3")
    out = sb3.train(config, tmp_path / "run", progress_bar=False)
    assert out == tmp_path / "run"
    saved = json.loads((out / "config.json").read_text())
    assert {k: saved[k] for k in config} == json.loads(json.dumps(config))
    assert saved["finished"]["steps"] >= 320 and (out / "best_model.zip").is_file()
    world = World(make_config("paper_2d_swarm", n_agents=5), num_envs=2)
    world.reset(seed=1)
    policy = sb3.load(out, world)
    obs = world.observe()
    np.testing.assert_array_equal(policy.act_batch(obs), load_policy(out, world.layout).act_batch(obs))
    assert np.abs(policy.act_batch(obs)).max() > 0


def _benchmarl_like(sb3_config: dict) -> dict:
    """The same run as BenchMARL's config.json spells it (world overrides and encoding in ``task``)."""
    over = dict(sb3_config["world_overrides"])
    return {
        "backend": "benchmarl",
        "algo": "mappo",
        "scenario": sb3_config["scenario"],
        "seed": sb3_config["seed"],
        "task": {"max_steps": over.pop("max_cycles"), "frame": "gradient", "action_scale": 8.0, "overrides": over},
        "eval_episodes": sb3_config["eval_episodes"],
        "eval_seed": sb3_config["eval_seed"],
        "eval_overrides": sb3_config["eval_overrides"],
    }


def test_one_run_config_and_one_held_out_protocol():
    common = runs.common_config("paper_2d_swarm", 4, {"n_agents": 6, "failure_schedule": ((0.05, 2),)}, None, 2, 7)
    assert common["eval_seed"] == 4 + runs.EVAL_SEED_OFFSET
    assert common["world_overrides"]["start_jitter"] == runs.DEFAULT_WORLD_OVERRIDES["start_jitter"]
    assert common["eval_overrides"] == runs.DEFAULT_EVAL_OVERRIDES
    sb3_config = {**common, "env_kwargs": {"frame": "gradient", "action_scale": 8.0}}
    a, b = runs.RunConfig.of(sb3_config), runs.RunConfig.of(_benchmarl_like(sb3_config))
    assert a.world_overrides["failure_schedule"] == ((0.05, 2),)  # JSON lists back to tuples
    held_out = a.held_out_world()
    assert held_out.max_cycles == make_config("paper_2d_swarm").max_cycles and held_out.start_jitter == 0.05
    assert held_out.n_agents == 6 and b.held_out_world().flat() == held_out.flat() and a.layout() == b.layout()
    with pytest.raises(ValueError):
        runs.common_config("paper_2d_swarm", 0, None, {"start_jitter": -1}, 1, None)
    with pytest.raises(TypeError):
        runs.common_config("paper_2d_swarm", 0, {"no_such_field": 1}, None, 1, None)


def test_held_out_evaluation_is_the_same_for_every_backend_config():
    class Still:
        def act_batch(self, obs):
            return np.zeros(obs.shape[:-1] + (2,))

    common = runs.common_config("paper_2d_swarm", 0, {"n_agents": 5}, None, 2, 6)
    sb3_config = {**common, "env_kwargs": {"frame": "gradient", "action_scale": 8.0}}
    first = runs.evaluate_held_out(Still(), sb3_config)
    np.testing.assert_equal(runs.evaluate_held_out(Still(), {**_benchmarl_like(sb3_config), "eval_steps": 6}), first)
    assert np.isfinite(first["reward"]) and first["reward"] < 0  # standing off the boundary costs
    other_seed = runs.evaluate_held_out(Still(), {**sb3_config, "eval_seed": 7})
    assert other_seed["mean_error"] != first["mean_error"]


def test_best_checkpoint_rule():
    assert runs.is_better({"reward": -0.5}, -np.inf) and runs.is_better({"reward": -0.4}, -0.5)
    assert not runs.is_better({"reward": -0.5}, -0.5) and not runs.is_better({"reward": -0.6}, -0.5)


def test_every_backend_config_has_the_shared_record_and_protocol():
    """The run configs the backends' own ``build_config`` write (BenchMARL's where it is installed)
    hold the same scenario, seeds, world and evaluation protocol, and evaluate alike."""
    from agents import rllib_train

    class Still:
        def act_batch(self, obs):
            return np.zeros(obs.shape[:-1] + (2,))

    over = {"n_agents": 5, "max_cycles": 40}
    configs = {"sb3": train_mod.build_config("paper_2d_swarm", "ppo", 320, 1, 2, over, None, None, 1, 2, 1, 1)}
    try:  # each records its framework's version: where its extra is installed
        configs["rllib"] = rllib_train.build_config("paper_2d_swarm", 320, None, 0, 2, eval_episodes=2, world_overrides=over)
    except ImportError:
        pass
    try:
        from agents import benchmarl_train

        configs["benchmarl"] = benchmarl_train.build_config("paper_2d_swarm", "mappo", 320, 1, 2, eval_episodes=2, overrides=over)
    except ImportError:
        pass
    records = {name: runs.RunConfig.of(c) for name, c in configs.items()}
    for name, record in records.items():
        assert (record.scenario, record.seed, record.eval_seed, record.eval_episodes) == ("paper_2d_swarm", 2, 2 + runs.EVAL_SEED_OFFSET, 2), name
        assert record.total_steps == 320, name
        assert record.eval_overrides == runs.DEFAULT_EVAL_OVERRIDES, name
        assert (record.frame, record.action_scale) == ("gradient", runs.DEFAULT_ACTION_SCALE), name
        assert record.world_config().n_agents == 5 and record.held_out_world().max_cycles == 1000, name
    first = runs.evaluate_held_out(Still(), configs["sb3"], steps=8)
    for name, config in configs.items():
        np.testing.assert_equal(runs.evaluate_held_out(Still(), config, steps=8), first, err_msg=name)


def test_a_run_at_last_is_its_final_model_and_is_refused_where_there_is_none(tmp_path):
    import shutil

    from agents.backends import make_any_policy

    src = "docs/rl/ppo_deepsets"
    run = tmp_path / "run"
    (run / "last").mkdir(parents=True)
    shutil.copyfile(f"{src}/config.json", run / "config.json")
    for f in ("policy.json", "policy.safetensors"):  # the final model only: no best checkpoint at the top
        shutil.copyfile(f"{src}/{f}", run / "last" / f)
    world = World(make_config("paper_2d_swarm", start_jitter=0.05), num_envs=2)
    world.reset(seed=3)
    obs = world.observe()
    assert policy_spec_problem(f"ppo:{run}@last") is None
    np.testing.assert_array_equal(make_any_policy(f"ppo:{run}@last", world).act_batch(obs),
                                  make_any_policy(f"ppo:{src}", world).act_batch(obs))
    from agents.safe_policy import UnsafePolicyError

    with pytest.raises(UnsafePolicyError, match="has no policy.json"):  # without @last: the best checkpoint, which it lacks
        make_any_policy(f"ppo:{run}", world)
    assert "no final model (last/policy.json)" in policy_spec_problem(f"ppo:{src}@last")
    assert "is for SB3 runs" in policy_spec_problem(f"rllib:{run}@last")
