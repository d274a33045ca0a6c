"""Warm starts (:mod:`agents.warm_start`): a new run's network from a saved policy, without pickle."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch
from tiny_ppo import TINY

from agents import train as train_mod
from agents.warm_start import WarmStartError, checked_warm_start, policy_directory, warm_start
from swarm_cli import main


def _fresh(spec: str | None, **hp) -> tuple[dict, object, object]:
    """A run's config, normalised env and untrained model (seed 0) on ``paper_2d_single``."""
    config = train_mod.build_config("paper_2d_single", "ppo", 64, 2, 0, {}, {**TINY, **hp}, None, 10**9, 1, 10**9, 1,
                                    warm_start=spec)
    venv = train_mod.normalised_env(config, train_mod.make_vec_env(config))
    return config, venv, train_mod.make_model(config, venv, None)


def _state(model) -> dict[str, torch.Tensor]:
    return {k: v.clone() for k, v in model.policy.state_dict().items()}


def test_a_warm_start_begins_from_the_policys_weights_and_statistics(tiny_ppo_run):
    saved = json.loads((tiny_ppo_run / "last" / "policy.json").read_text())
    config, venv, model = _fresh(f"ppo:{tiny_ppo_run}@last")
    assert config["warm_start"] == {"policy": f"ppo:{tiny_ppo_run}@last", "weights_sha256": saved["weights_sha256"]}
    random_start = _state(model)
    warm_start(model, venv, config["warm_start"])
    from safetensors.torch import load_file

    weights = load_file(str(tiny_ppo_run / "last" / "policy.safetensors"))
    changed = 0
    for name, tensor in model.policy.state_dict().items():
        torch.testing.assert_close(tensor, weights[name], rtol=0, atol=0)
        changed += not torch.equal(tensor, random_start[name])
    assert changed > 0  # the random start was replaced
    np.testing.assert_array_equal(venv.obs_rms.mean, saved["normalisation"]["obs_mean"])
    np.testing.assert_array_equal(venv.obs_rms.var, saved["normalisation"]["obs_var"])
    assert venv.obs_rms.count >= 1e6  # the loaded statistics are not replaced by the first rollout


def test_a_run_with_a_warm_start_trains_on_from_it_and_records_it(tiny_ppo_run, tmp_path):
    out = tmp_path / "warm"
    train_mod.train("paper_2d_single", total_steps=32, num_envs=2, seed=5, out=str(out), eval_every=10**9,
                    eval_episodes=1, eval_steps=5, progress_bar=False, hyperparams={**TINY, "learning_rate": 1e-6, "lr_schedule": "constant"},
                    warm_start=f"ppo:{tiny_ppo_run}@last")
    config = json.loads((out / "config.json").read_text())
    assert config["warm_start"]["policy"] == f"ppo:{tiny_ppo_run}@last"
    from safetensors.torch import load_file

    before = load_file(str(tiny_ppo_run / "last" / "policy.safetensors"))
    after = load_file(str(out / "last" / "policy.safetensors"))
    gap = max(float((after[k] - before[k]).abs().max()) for k in before)
    assert 0 < gap < 1e-3  # trained on (a learning rate of 1e-6 moves it a little), not restarted


@pytest.mark.parametrize(("hp", "match"), [
    ({"net_arch": [32, 32]}, "network differs from the run's in net_arch"),
    ({"encoder": "deepsets"}, "the policy's class is ActorCriticPolicy, the run's is SwarmPolicy"),
])
def test_a_policy_that_does_not_fit_is_refused_by_name_and_changes_nothing(tiny_ppo_run, hp, match):
    config, venv, model = _fresh(f"ppo:{tiny_ppo_run}@last", **hp)
    before = _state(model)
    mean = venv.obs_rms.mean.copy() if venv.norm_obs else None
    with pytest.raises(WarmStartError, match=match):
        warm_start(model, venv, config["warm_start"])
    for name, tensor in model.policy.state_dict().items():
        assert torch.equal(tensor, before[name])
    if venv.norm_obs:
        np.testing.assert_array_equal(venv.obs_rms.mean, mean)


def test_another_worlds_observations_are_refused_and_nothing_is_written(tiny_ppo_run, tmp_path):
    out = tmp_path / "other"
    with pytest.raises(WarmStartError, match=r"observation_space has shape \(\d+,\), the run's has \(\d+,\)"):
        train_mod.train("paper_2d_swarm", total_steps=32, num_envs=1, out=str(out), progress_bar=False,
                        hyperparams=TINY, warm_start=f"ppo:{tiny_ppo_run}@last", n_agents=5)
    assert not out.exists()


def test_changed_weights_and_bad_specs_are_refused(tiny_ppo_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(tiny_ppo_run / "last", copy / "last")
    shutil.copyfile(tiny_ppo_run / "config.json", copy / "config.json")
    record = checked_warm_start(f"ppo:{copy}@last")
    with pytest.raises(WarmStartError, match="its weights changed since the run was configured"):
        config, venv, model = _fresh(None)
        warm_start(model, venv, {**record, "weights_sha256": "0" * 64})
    for spec, match in [(str(tiny_ppo_run), "expected pretrained:NAME, ppo:DIR or ppo:DIR@last"),
                        (f"ppo:{tmp_path / 'none'}", "no policy.json in"),
                        ("pretrained:nope", "unknown pretrained policy 'nope'")]:
        with pytest.raises(ValueError, match=match):
            policy_directory(spec)
    meta = json.loads((copy / "last" / "policy.json").read_text())
    (copy / "last" / "policy.json").write_text(json.dumps({**meta, "algo": "sac"}))
    with pytest.raises(ValueError, match="takes a PPO policy, got algo 'sac'"):
        checked_warm_start(f"ppo:{copy}@last")
    with pytest.raises(ValueError, match="got algo 'sac'"):
        train_mod.build_config("paper_2d_single", "sac", 64, 2, 0, {}, None, None, 1, 1, 1, 1,
                               warm_start=f"ppo:{tiny_ppo_run}@last")


@pytest.mark.parametrize("name", ["generalist_2d_stage2", "generalist_3d_stage1"])
def test_a_recipes_warm_start_fits_its_network_and_starts_it(name):
    """The shipped base a recipe starts from loads into the network the recipe builds, every tensor."""
    from agents.recipes import recipe

    kwargs = recipe(name)
    spec = kwargs.pop("warm_start")
    named = set(train_mod.train.__code__.co_varnames)
    config = train_mod.build_config(
        kwargs["scenario"], "ppo", 64, 1, 0, {k: v for k, v in kwargs.items() if k not in named},
        kwargs["hyperparams"], kwargs["env_kwargs"], 10**9, 1, 10**9, 1, train_mix=kwargs["train_mix"], warm_start=spec)
    venv = train_mod.normalised_env(config, train_mod.make_vec_env(config))
    model = train_mod.make_model(config, venv, None)
    warm_start(model, venv, config["warm_start"])
    from safetensors.torch import load_file

    base = load_file(str(policy_directory(spec) / "policy.safetensors"))
    state = model.policy.state_dict()  # the file holds each shared tensor once (the encoder's aliases)
    assert base and all(torch.equal(state[k], t) for k, t in base.items())


def test_the_command_line_refuses_a_warm_start_that_does_not_fit(tiny_ppo_run, tmp_path, capsys):
    out = tmp_path / "cli"
    with pytest.raises(SystemExit) as exc:
        main(["train", "--scenario", "paper_2d_single", "--num-envs", "2", "--total-steps", "32", "--hp", "n_steps=16",
              "--hp", "batch_size=32", "--hp", "net_arch=[32,32]", "--no-progress-bar", "--out", str(out),
              "--warm-start", f"ppo:{tiny_ppo_run}@last"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "argument --warm-start:" in err and "net_arch" in err and "Traceback" not in err
    assert not out.exists()


def test_a_reward_that_pays_agents_to_leave_is_warned_of(tmp_path, monkeypatch):
    """The error term at 100% is ``w_error * error_scale * log(1 + 1 / error_scale)``: 0.41 a step at
    60 and 0.001 (the recipes' 0.5 bonus covers it), 0.83 at 120."""
    def config(closing=None, **overrides):
        return train_mod.build_config("paper_2d_swarm", "ppo", 10, 1, 0, {"error_scale": 0.001, **overrides}, None,
                                      None, 1, 1, 1, 1, closing_penalty=closing)

    assert train_mod.leaving_pays(config(w_error=60, alive_bonus=0.5)) is None
    assert train_mod.leaving_pays(config(w_error=120, alive_bonus=1.0)) is None
    assert train_mod.leaving_pays(config(w_error=120)) is None  # no bonus: nothing to compare
    why = train_mod.leaving_pays(config(w_error=120, alive_bonus=0.5))
    assert why.startswith("the error term at 100% relative error costs 0.83 a step, more than alive_bonus 0.5")
    why = train_mod.leaving_pays(config({"weight": 3.0}, w_error=60, alive_bonus=0.5))
    assert why.startswith("the closing-speed term at its worst costs 3.00 a step")
    # a mixture's draws are checked with their own reward terms over the run's
    run_3d = {"scenario": "paper_3d_surface", "world_overrides": {"error_scale": 0.001, "w_error": 120, "alive_bonus": 1.0}}
    assert train_mod.leaving_pays({**run_3d, "train_mix": "generalist_3d_curve_paid"}) is None  # 1.66 against 2
    from agents import world_mix

    mix = world_mix.with_draw_overrides(world_mix.GENERALIST_3D, ("curve",), {"w_error": 480, "alive_bonus": 2.0}, "greedy")
    monkeypatch.setitem(world_mix.MIXTURES, "greedy", mix)
    why = train_mod.leaving_pays({**run_3d, "train_mix": "greedy"})
    assert why.startswith("the error term at 100% relative error costs 3.32 a step (draw 'curve' of 'greedy'), "
                          "more than alive_bonus 2 pays")
    # every draw is checked, not the first or the last alone: a run without a bonus, a first draw
    # without one, and an overpaid draw in the middle
    mid = world_mix.with_draw_overrides(world_mix.GENERALIST_3D, ("moving",), {"w_error": 480, "alive_bonus": 2.0}, "mid")
    monkeypatch.setitem(world_mix.MIXTURES, "mid", mid)
    no_bonus = {**run_3d, "world_overrides": {"error_scale": 0.001, "w_error": 120}}
    assert "(draw 'moving' of 'mid')" in train_mod.leaving_pays({**no_bonus, "train_mix": "mid"})
    bad = world_mix.with_draw_overrides(world_mix.GENERALIST_3D, ("curve",), {"not_a_field": 1}, "bad")
    monkeypatch.setitem(world_mix.MIXTURES, "bad", bad)
    with pytest.raises(TypeError, match=r"not_a_field.*\(draw 'curve' of 'bad'\)"):
        train_mod.leaving_pays({**run_3d, "train_mix": "bad"})
    monkeypatch.chdir(tmp_path)
    with pytest.warns(UserWarning, match="earns more by leaving the domain"):
        with pytest.raises(WarmStartError):  # warned before the run starts (which this bad warm start stops)
            train_mod.train("paper_2d_swarm", total_steps=32, num_envs=1, progress_bar=False, hyperparams=TINY,
                            warm_start="pretrained:generalist_2d", n_agents=5, w_error=120, alive_bonus=0.5,
                            error_scale=0.001)


def test_a_recipe_runs_from_the_warm_start_given_in_place_of_its_own():
    from agents.recipes import recipe

    parser = train_mod.build_parser()
    own = train_mod.recipe_call(parser, parser.parse_args(["--recipe", "generalist_3d_stage1"]))
    assert own == recipe("generalist_3d_stage1") and own["warm_start"] == "pretrained:generalist_3d_base"
    other = train_mod.recipe_call(parser, parser.parse_args(["--recipe", "generalist_3d_stage1", "--warm-start",
                                                             "pretrained:generalist_3d", "--total-steps", "64"]))
    assert other == {**own, "warm_start": "pretrained:generalist_3d", "total_steps": 64}


def test_settings_that_change_what_an_action_means_are_refused(tiny_ppo_run):
    config, venv, model = _fresh(f"ppo:{tiny_ppo_run}@last")
    before = _state(model)
    trained = json.loads((tiny_ppo_run / "config.json").read_text())["env_kwargs"]
    with pytest.raises(WarmStartError, match=r"another meaning .*action_scale 4.0 \(policy "):
        warm_start(model, venv, config["warm_start"], {**trained, "action_scale": 4.0})
    assert all(torch.equal(t, before[k]) for k, t in model.policy.state_dict().items())
    warm_start(model, venv, config["warm_start"], dict(trained))  # the same settings: accepted


def test_weights_that_no_longer_match_their_json_are_refused(tiny_ppo_run, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(tiny_ppo_run / "last", copy / "last")
    record = checked_warm_start(f"ppo:{copy}@last")
    weights = copy / "last" / "policy.safetensors"
    weights.write_bytes(weights.read_bytes()[:-4] + b"\0\0\0\0")
    with pytest.raises(ValueError, match="does not match the SHA-256"):
        checked_warm_start(f"ppo:{copy}@last")
    config, venv, model = _fresh(None)
    with pytest.raises(WarmStartError, match="does not match the SHA-256"):
        warm_start(model, venv, record)


def test_a_warm_started_run_resumes_from_its_own_checkpoint(tiny_ppo_run, tmp_path):
    copy, out = tmp_path / "copy", tmp_path / "warm"
    shutil.copytree(tiny_ppo_run, copy)
    train_mod.train("paper_2d_single", total_steps=64, num_envs=2, seed=5, out=str(out), eval_every=10**9,
                    eval_episodes=1, eval_steps=5, checkpoint_every=32, progress_bar=False, hyperparams=TINY,
                    warm_start=f"ppo:{copy}@last")
    shutil.rmtree(copy)  # a resume reads the run's own checkpoint, not the policy it started from
    with pytest.raises(ValueError, match="a resumed run continues its own model"):
        train_mod.train(resume=str(out), total_steps=96, warm_start=f"ppo:{tiny_ppo_run}@last")
    train_mod.train(resume=str(out), total_steps=96, progress_bar=False)
    config = json.loads((out / "config.json").read_text())
    assert config["finished"]["steps"] >= 96 and config["warm_start"]["policy"] == f"ppo:{copy}@last"
