"""Training over a mixture of worlds (:mod:`agents.world_mix`) and the recipes of the shipped
generalists (:mod:`agents.recipes`, ``swarm-env train --recipe``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from agents import train as train_mod
from agents import world_mix
from agents.backends import make_any_policy
from agents.recipes import RECIPES, recipe
from agents.world_mix import Draw, Mixture, WorldMixVecEnv, get_mixture, sized_overrides
from swarm_env import make_config
from swarm_env.world import World

LOCAL = {"frame": "gradient_log", "action_scale": 12.0}

TINY = Mixture(
    name="tiny",
    sizes=(4, 6, 6),
    draws=(
        Draw("swarm", "paper_2d_swarm", {"max_cycles": 5}, None, 1.0),
        Draw("ellipse", "ellipse_2d", {"max_cycles": 7}, (6,), 1.0),
        Draw("gyre", "gyre_2d", {"max_cycles": 5}, (6,), 2.0),
    ),
    faults=("clean", "noisy", "lag"),
    validation=(("swarm", "paper_2d_swarm", {"n_agents": 5}), ("gyre", "gyre_2d", {"n_agents": 5})),
)


def test_each_slot_keeps_its_size_and_draws_worlds_and_faults_at_every_reset():
    env = WorldMixVecEnv(TINY, seed=3, env_kwargs=LOCAL)
    obs = env.reset()
    assert env.num_envs == 16 and obs.shape == (16, env.observation_space.shape[0])
    seen: set[str] = set(env.kinds_now)
    for _ in range(60):
        obs, rew, done, info = env.step(np.zeros((16, 2), np.float32))
        assert obs.shape == (16, env.observation_space.shape[0]) and np.isfinite(obs).all()
        for m, world in enumerate(env.worlds):
            assert world.n_agents == TINY.sizes[m]
        seen |= set(env.kinds_now)
    worlds = {k.split("/")[0] for k in seen}
    faults = {k.split("/")[1] for k in seen}
    assert worlds == {"swarm", "ellipse", "gyre"} and faults == {"clean", "noisy", "lag"}
    # the slot of 4 agents only ever runs the world that allows any size
    assert env.kinds_now[0].startswith("swarm/")


def test_an_episode_end_keeps_the_autoreset_contract_and_redraws_that_slot_only():
    env = WorldMixVecEnv(Mixture("one", (3, 5), (Draw("swarm", "paper_2d_swarm", {"max_cycles": 4}),),
                                 ("clean", "lag"), ()), seed=0, env_kwargs=LOCAL)
    env.reset()
    before = list(env.worlds)
    for _ in range(4):
        obs, rew, done, info = env.step(np.zeros((8, 2), np.float32))
    assert done.all() and all("terminal_observation" in i for i in info)
    assert all(a is not b for a, b in zip(before, env.worlds))
    assert all((w.config.actuation_lag > 0) == k.endswith("/lag") for w, k in zip(env.worlds, env.kinds_now))


def test_a_world_whose_layout_differs_is_refused_by_name():
    bad = Mixture("bad", (25, 25), (Draw("swarm", "paper_2d_swarm", {}, None, 1.0),
                                    Draw("gyre_flow", "gyre_2d", {"observe_flow": True}, None, 1.0)),
                  ("clean",), ())
    with pytest.raises(ValueError, match=r"mixture 'bad' have 2 observation layouts .*gyre_flow \(N = 25\): .*'flow_velocity'"):
        WorldMixVecEnv(bad, env_kwargs=LOCAL)
    with pytest.raises(ValueError, match="unknown training mixture 'nope'; expected one of"):
        get_mixture("nope")
    with pytest.raises(ValueError, match="slot of 7 agents and no world of that size"):
        WorldMixVecEnv(Mixture("x", (7,), (Draw("e", "ellipse_2d", {}, (25,)),), ("clean",), ()), env_kwargs=LOCAL)


def test_a_ring_start_is_widened_with_the_swarm_size_as_in_the_swarm_tasks():
    # the benchmark's swarm tasks: N = 50 on a ring of radius 0.8, N = 100 on 1.6 (0.4 at N = 25)
    assert sized_overrides("paper_2d_swarm", 50)["start_radius"] == pytest.approx(0.8)
    assert sized_overrides("paper_2d_swarm", 100)["start_radius"] == pytest.approx(1.6)
    assert sized_overrides("paper_2d_swarm", 10) == {"n_agents": 10}
    assert "start_radius" not in sized_overrides("gyre_2d", 50)  # a blob start is not a ring


def test_long_episodes_lengthens_one_slot_size_only_and_keeps_the_odds_of_each_world():
    base = world_mix.GENERALIST_2D
    long = get_mixture("generalist_2d_long100")
    for n in (10, 25, 50):
        assert [(d.label, d.overrides, d.weight) for d in long.draws_for(n)] == [
            (d.label, d.overrides, d.weight) for d in base.draws_for(n)]
    assert [(d.label, d.weight) for d in long.draws_for(100)] == [
        ("swarm_long", 2.0), ("moving_a010_long", 1.0), ("moving_a015_long", 1.0)]
    assert all(d.overrides["max_cycles"] == 1000 for d in long.draws_for(100))
    assert long.validation == base.validation and long.faults == base.faults
    # in a run, the slot of 5 runs 9 steps where the slot of 3 runs the run's 4
    mix = world_mix.long_episodes(Mixture("one", (3, 5), (Draw("swarm", "paper_2d_swarm", {}),), ("clean",), ()),
                                  5, 9, "one_long")
    env = WorldMixVecEnv(mix, seed=0, env_kwargs=LOCAL, overrides={"max_cycles": 4})
    env.reset()
    ends = []
    for t in range(1, 10):
        _, _, done, _ = env.step(np.zeros((8, 2), np.float32))
        ends += [(t, bool(done[:3].all()), bool(done[3:].all()))] if done.any() else []
    assert ends == [(4, True, False), (8, True, False), (9, False, True)]


def test_draw_overrides_reach_the_env_of_the_named_draws_only():
    long = get_mixture("generalist_2d_long100")
    for name, gyres in (("generalist_2d_gyre_room", {"separation_distance": 0.06}),
                        ("generalist_2d_gyre_wide", {"error_scale": 0.1, "w_error": 10, "alive_bonus": 3.0}),
                        ("generalist_2d_gyre_wide_half", {"error_scale": 0.1, "w_error": 5, "alive_bonus": 1.5}),
                        ("generalist_2d_gyre_wide_room", {"error_scale": 0.1, "w_error": 5, "alive_bonus": 1.5,
                                                          "separation_distance": 0.06}),
                        ("generalist_2d_gyre_wide_spaced", {"error_scale": 0.1, "w_error": 5, "alive_bonus": 1.5,
                                                            "w_collision": 90})):
        mix = get_mixture(name)
        for a, b in zip(mix.draws, long.draws, strict=True):
            if a.label in ("gyre", "random_gyre"):
                assert a.overrides == {**b.overrides, **gyres}, name
            else:
                assert a == b, name
        assert mix.validation == long.validation and mix.sizes == long.sizes
    # the override reaches the reward of the world drawn: a one-draw mixture of the gyre
    mix = world_mix.with_draw_overrides(
        Mixture("g", (25,), (Draw("gyre", "gyre_2d", {"separation_distance": 0.1}),), ("clean",), ()),
        ("gyre",), {"separation_distance": 0.06}, "g_room")
    env = WorldMixVecEnv(mix, seed=0, env_kwargs=LOCAL, overrides={"separation_distance": 0.1, "min_distance": 0.05})
    env.reset()
    assert env.worlds[0].config.separation_distance == 0.06
    with pytest.raises(ValueError, match=r"has no draw \['gyres'\]; its draws are \['gyre'\]"):
        world_mix.with_draw_overrides(mix, ("gyres",), {}, "x")
    with pytest.raises(TypeError, match=r"got the string 'gyre'; write \('gyre',\)"):
        world_mix.with_draw_overrides(mix, "gyre", {}, "x")


def test_approach_twins_start_each_unset_world_twice_as_often_on_short_episodes():
    lag, approach = get_mixture("generalist_2d_lag_heavy"), get_mixture("generalist_2d_approach")
    assert approach.draws[:len(lag.draws)] == lag.draws
    assert approach.faults == lag.faults and approach.sizes == lag.sizes and approach.validation == lag.validation
    twins = approach.draws[len(lag.draws):]
    # the paper worlds of the slots of 10, 25 and 50 (the run's 300 steps); the N = 100 slot's
    # 1000-step draws, the gyres and split-merge set their own length and get no twin
    assert [d.label for d in twins] == ["swarm_approach", "moving_a010_approach", "moving_a015_approach",
                                        "ellipse_approach", "random_field_approach"]
    for twin in twins:
        first = next(d for d in lag.draws if d.label == twin.label.removesuffix("_approach"))
        assert (twin.scenario, twin.sizes, twin.weight) == (first.scenario, first.sizes, first.weight)
        assert twin.overrides == {**first.overrides, "max_cycles": 100}
    # in a run, the twin's episodes end at its length and the world's own at the run's
    mix = world_mix.approach_twins(Mixture("one", (3,), (Draw("swarm", "paper_2d_swarm", {}),
                                                         Draw("set", "paper_2d_swarm", {"max_cycles": 6}, None, 0.0)),
                                           ("clean",), ()), 2, "one_twins")
    assert [d.label for d in mix.draws] == ["swarm", "set", "swarm_approach"]
    env = WorldMixVecEnv(mix, seed=0, env_kwargs=LOCAL, overrides={"max_cycles": 5})
    env.reset()
    lengths, t = [], 0
    for step in range(1, 40):
        _, _, done, _ = env.step(np.zeros((3, 2), np.float32))
        if done.all():
            lengths.append(step - t)
            t = step
    assert set(lengths) == {2, 5} and lengths.count(2) > 0 and lengths.count(5) > 0


def test_validation_world_is_the_world_evaluate_mixture_measures_and_refuses_an_unknown_label():
    from agents.runs import RunConfig

    run = RunConfig.of(recipe("generalist_2d") | {"backend": "ppo", "seed": 3, "eval_seed": 7,
                                                   "world_overrides": {"start_jitter": 0.2, "max_cycles": 300}})
    world = world_mix.validation_world(run, "fault_lag")
    # the benchmark's fault_lag task: the paper's swarm with lag, its own 1000 steps, evaluation jitter
    assert world.name == "paper_2d_swarm_lag" and world.max_cycles == 1000 and world.start_jitter == 0.05
    assert world.actuation_lag > 0
    with pytest.raises(ValueError, match=r"mixture 'generalist_2d' has no validation world 'lag'; expected one of \['ellipse'"):
        world_mix.validation_world(run, "lag")


def test_the_gyre_heavy_mixture_draws_the_gyres_four_times_as_often():
    heavy, long = get_mixture("generalist_2d_gyre_heavy"), get_mixture("generalist_2d_long100")
    weights = {d.label: d.weight for d in heavy.draws_for(25)}
    assert weights.pop("gyre") == weights.pop("random_gyre") == 4 * 1.5
    assert weights == {d.label: d.weight for d in long.draws_for(25) if "gyre" not in d.label}
    assert [d.overrides for d in heavy.draws] == [d.overrides for d in long.draws]


def test_the_curve_mixture_puts_six_slots_on_the_curve():
    curve = get_mixture("generalist_3d_curve")
    assert curve.sizes == (125, 125, 14, 14, 14, 14, 14, 14)
    assert curve.draws == world_mix.GENERALIST_3D.draws and curve.validation == world_mix.GENERALIST_3D.validation
    assert [d.label for d in curve.draws_for(14)] == ["curve"]
    paid = get_mixture("generalist_3d_curve_paid")
    assert paid.sizes == curve.sizes
    assert [d.overrides for d in paid.draws_for(14)] == [{"start_jitter": 0.1, "w_error": 240, "alive_bonus": 2.0}]
    assert paid.draws_for(125) == curve.draws_for(125)
    spheres = get_mixture("generalist_3d_curve_spheres")
    assert spheres.sizes == (125, 125, 125, 14, 14, 14, 14, 14, 14) and spheres.draws == curve.draws


def test_train_mix_list_prints_every_mixture_with_its_worlds(capsys):
    assert train_mod.main(["--train-mix", "list"]) == 0
    out = capsys.readouterr().out
    for name, mix in world_mix.MIXTURES.items():
        assert f"{name}: slots of {', '.join(map(str, mix.sizes))} agents" in out
    assert "  swarm_long: paper_2d_swarm {'max_cycles': 1000}, weight 2, N = 100" in out
    assert "  gyre: gyre_2d {'max_cycles': 1000, 'start_jitter': 0.05}, weight 1.5, N = 25" in out


def test_every_shipped_mixture_draws_worlds_of_one_layout():
    for name, mix in world_mix.MIXTURES.items():
        # a mixture without a recipe of its name is a pilot's, derived from a 2D or a 3D recipe
        pilot_of = "generalist_3d_stage1" if name.startswith("generalist_3d") else "generalist_2d_stage2"
        env_kwargs = dict(RECIPES[name if name in RECIPES else pilot_of]["env_kwargs"])
        layouts = set()
        for draw in mix.draws:
            for n in sorted(set(mix.sizes)):
                if draw.sizes is None or n in draw.sizes:
                    cfg = make_config(draw.scenario, **{**sized_overrides(draw.scenario, n), **draw.overrides})
                    from swarm_env.vector import BoundaryVecEnv

                    env = BoundaryVecEnv(cfg, num_envs=1, **env_kwargs)
                    layouts.add(tuple((k, s.start, s.stop) for k, s in env.obs_layout.items()))
        assert len(layouts) == 1, name


def test_a_mixture_run_is_chosen_on_its_validation_worlds_and_acts_at_any_size(tmp_path, monkeypatch):
    monkeypatch.setitem(world_mix.MIXTURES, "tiny", TINY)
    train_mod.train("paper_2d_swarm", total_steps=1600, seed=0, out=tmp_path, train_mix="tiny",
                    hyperparams={"n_steps": 16, "batch_size": 256, "n_epochs": 1, "encoder": "deepsets"},
                    env_kwargs={**LOCAL, "history": 2}, eval_every=800, eval_episodes=1, eval_steps=6,
                    progress_bar=False)
    config = json.loads((tmp_path / "config.json").read_text())
    assert config["train_mix"] == "tiny" and config["slots"] == 16
    import csv

    rows = list(csv.DictReader(open(tmp_path / "evaluations.csv")))
    assert {"swarm/mean_error", "gyre/mean_error", "gyre/collisions_after_5", "log_error_score"} <= set(rows[0])
    # the best model is the one with the highest log-error score over the validation worlds
    for row in rows:
        errors = [float(row["swarm/mean_error"]), float(row["gyre/mean_error"])]
        assert float(row["log_error_score"]) == pytest.approx(-np.mean(np.log10(errors)))
    best = json.loads((tmp_path / "best.json").read_text())
    assert float(best["log_error_score"]) == max(float(r["log_error_score"]) for r in rows)
    for scenario, n in (("paper_2d_swarm", 40), ("gyre_2d", 25), ("ellipse_2d", 12)):
        world = World(make_config(scenario, n_agents=n, start_jitter=0.05), num_envs=2)
        world.reset(seed=0)
        v = make_any_policy(f"ppo:{tmp_path}", world).act_batch(world.observe())
        assert v.shape == (2, n, 2) and np.isfinite(v).all() and np.abs(v).max() > 0
    with pytest.raises(ValueError, match="train_mix or train_faults, not both"):
        train_mod.build_config("paper_2d_swarm", "ppo", 100, 1, 0, {}, None, None, 10, 1, 10, 1,
                               train_faults=["clean"], train_mix="tiny")


def test_the_pick_measures_each_final_model_and_weighs_its_collisions_with_its_error_and_ships_it(tmp_path, monkeypatch):
    import shutil

    from agents import pretrained, recipes

    monkeypatch.setitem(world_mix.MIXTURES, "tiny", TINY)
    base = tmp_path / "base"
    train_mod.train("paper_2d_swarm", total_steps=800, seed=0, out=base, train_mix="tiny",
                    hyperparams={"n_steps": 16, "batch_size": 256, "n_epochs": 1, "encoder": "deepsets"},
                    env_kwargs=LOCAL, eval_every=10**6, eval_episodes=1, eval_steps=6, progress_bar=False)
    row = recipes.validate(base, episodes=1)
    # every validation world of the mixture, measured on the final model (last/)
    assert {"swarm/mean_error", "swarm/collisions_after_5", "gyre/mean_error", "gyre/collisions_after_5"} <= set(row)
    assert row["safe_worlds"] == sum(row[f"{w}/collisions_after_5"] <= 1 for w in ("swarm", "gyre"))
    assert row["log_error_score"] == pytest.approx(-np.mean(np.log10([row["swarm/mean_error"], row["gyre/mean_error"]])))
    # the measurement is kept with its protocol: read back as it is, measured again under another
    cache = base / "pick_validation.json"
    saved = json.loads(cache.read_text())
    saved["row"]["log_error_score"] = 99.0
    cache.write_text(json.dumps(saved))
    assert recipes.validate(base, episodes=1)["log_error_score"] == 99.0
    assert recipes.validate(base, episodes=2)["log_error_score"] == pytest.approx(row["log_error_score"], abs=2)
    assert json.loads(cache.read_text())["protocol"]["episodes"] == 2
    # measure: validate's measurement without its cache, and on other episodes with eval_seed
    kept = cache.read_text()
    protocol, same = recipes.measure(base, episodes=2)
    assert protocol == json.loads(kept)["protocol"] and same["log_error_score"] == json.loads(kept)["row"]["log_error_score"]
    protocol, other = recipes.measure(base, episodes=2, eval_seed=123)
    assert protocol["eval_seed"] == 123 and other["mean_error"] != same["mean_error"]
    assert cache.read_text() == kept  # nothing written
    # validate on a common eval_seed: measure's row, kept under its own protocol
    paired = recipes.validate(base, episodes=2, eval_seed=123)
    assert {k: paired[k] for k in ("mean_error", "pick_score")} == {k: other[k] for k in ("mean_error", "pick_score")}
    assert json.loads(cache.read_text())["protocol"] == protocol
    assert recipes.validate(base, episodes=2)["mean_error"] == same["mean_error"]  # the run's own seed again

    # three seeds: (collisions an episode on swarm, on gyre; log-error score)
    runs = []
    for i, (c_swarm, c_gyre, score) in enumerate([(0.0, 99.0, 2.0), (0.0, 1.0, 1.5), (9.0, 9.0, 2.2)]):
        run = tmp_path / f"seed_{i}"
        shutil.copytree(base, run)
        saved = json.loads((run / "pick_validation.json").read_text())
        saved["row"].update({"swarm/collisions_after_5": c_swarm, "gyre/collisions_after_5": c_gyre, "log_error_score": score})
        (run / "pick_validation.json").write_text(json.dumps(saved))
        runs.append(str(run))
    # pick score = log-error score - mean(log10(1 + collisions)): 1.0, 1.349, 1.2
    row = recipes.validate(runs[0], episodes=2)
    assert recipes.pick_score(row) == pytest.approx(2.0 - (0.0 + 2.0) / 2)
    assert recipes.safe_worlds(row) == 1
    # seed 1 is the safest, though its error score is the worst
    assert recipes.pick(runs, episodes=2) == runs[1]
    # seed 2 collides 9 times on each world, seed 0 99 times on one: the smooth score prefers seed 2
    assert recipes.pick([runs[0], runs[2]], episodes=2) == runs[2]
    monkeypatch.setattr(pretrained, "ROOT", tmp_path / "pkg")
    (tmp_path / "pkg").mkdir()
    dest = recipes.ship(runs[1], "mine")
    assert (dest / "policy.json").read_text() == (base / "last" / "policy.json").read_text()
    assert json.loads((dest / "config.json").read_text())["seed"] == 0


def test_the_pick_command_refuses_runs_without_a_final_model_and_bad_counts(tmp_path, capsys):
    from agents import recipes

    for argv, message in ((["--runs", str(tmp_path / "nothing")], "final model (last/policy.json)"),
                          (["--runs", str(tmp_path), "--episodes", "0"], "--episodes must be a positive"),
                          (["--runs", str(tmp_path), "--threads", "0"], "--threads must be a positive"),
                          (["--runs", str(tmp_path), "--eval-seed", "-1"], "--eval-seed must be a non-negative")):
        with pytest.raises(SystemExit):
            recipes.main(argv)
        assert message in capsys.readouterr().err
    with pytest.raises(ValueError, match="not trained on a mixture of worlds"):
        recipes.validate("docs/rl/ppo_deepsets")


def test_a_recipe_is_the_whole_run_and_refuses_other_settings(capsys):
    kwargs = recipe("generalist_2d_base")
    assert kwargs["train_mix"] == "generalist_2d" and kwargs["separation_distance"] > kwargs.get("min_distance", 0.05)
    kwargs["hyperparams"]["encoder"] = "mlp"  # a copy: the registry is unchanged
    assert RECIPES["generalist_2d_base"]["hyperparams"]["encoder"] == "deepsets"
    with pytest.raises(SystemExit):
        train_mod.main(["--recipe", "generalist_2d_stage2", "--num-envs", "3"])
    assert "--num-envs cannot be combined with a recipe" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # generalist_2d_imitation is made by imitation, and the refusal names its command
        train_mod.main(["--recipe", "generalist_2d_imitation"])
    assert "python -m agents.imitation --recipe generalist_2d_imitation" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        train_mod.main(["--recipe", "nope"])
    assert "unknown recipe 'nope'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        train_mod.main(["--train-mix", "generalist_2d", "--train-faults", "clean"])
    assert "draws its own faults" in capsys.readouterr().err


def test_a_pilot_is_its_recipe_with_its_changes_and_the_script_s_arguments():
    from agents.pilots import pilot_call

    kwargs, seed, out = pilot_call("warm_x", "generalist_3d_stage1", ["2"], train_mix="generalist_3d_curve", w_error=240)
    assert (seed, out) == (2, "runs/warm_x/seed_2")
    assert kwargs == {**recipe("generalist_3d_stage1"), "train_mix": "generalist_3d_curve", "w_error": 240}
    assert kwargs["total_steps"] == 3_000_000  # the recipe's own, with no STEPS given
    kwargs, seed, out = pilot_call("warm_x", "generalist_2d_base", ["1", "500", "elsewhere"], total_steps=4_000_000)
    assert (kwargs["total_steps"], seed, out) == (500, 1, "elsewhere")  # STEPS over the changes' total_steps
    for argv in ([], ["0", "1", "out", "extra"]):
        with pytest.raises(SystemExit, match=r"usage: python warm_x.py SEED \[STEPS \[OUT\]\]"):
            pilot_call("warm_x", "generalist_2d_stage2", argv)


def test_the_padded_frame_puts_the_surface_and_the_curve_in_one_layout():
    from swarm_env.frames import encode_observation, frame_layout
    from swarm_env.vector import BoundaryVecEnv

    envs = {s: BoundaryVecEnv(s, num_envs=1, frame="world_padded", start_jitter=0.05)
            for s in ("paper_3d_surface", "paper_3d_curve")}
    assert envs["paper_3d_surface"].obs_layout == envs["paper_3d_curve"].obs_layout
    for env in envs.values():
        padded = env.reset()
        world = env.world.observe().reshape(padded.shape[0], -1)
        lay, wl = env.obs_layout, env.world.layout
        for name, s in wl.items():  # every world block, at its fixed place, unchanged
            np.testing.assert_array_equal(padded[:, lay[name].start:lay[name].start + s.stop - s.start], world[:, s])
        n_links = wl["link_mask"].stop - wl["link_mask"].start
        assert (padded[:, lay["link_mask"]][:, n_links:] == 0).all()  # the slots it has not: masked
        if "curve_offset" not in wl:
            assert (padded[:, lay["curve_offset"]] == 0).all()
    with pytest.raises(ValueError, match="'world_padded' .* needs a 3D world"):
        BoundaryVecEnv("paper_2d_swarm", num_envs=1, frame="world_padded")
    lossy = make_config("paper_3d_surface", message_loss=0.3)
    with pytest.raises(ValueError, match="no room for block 'link_age'"):
        frame_layout(World(lossy, 1).layout, "world_padded")
    world = World(lossy, 1)
    world.reset(seed=0)
    with pytest.raises(ValueError, match="no room for block 'link_age'"):
        encode_observation(world.observe(), world.layout, "world_padded")


def test_the_local_padded_frame_is_the_agents_own_axes_and_actions_come_back_in_them():
    from swarm_env.frames import decode_action
    from swarm_env.vector import BoundaryVecEnv

    envs = {s: BoundaryVecEnv(s, num_envs=1, frame="local_padded", action_scale=12.0, start_jitter=0.05)
            for s in ("paper_3d_surface", "paper_3d_curve")}
    assert envs["paper_3d_surface"].obs_layout == envs["paper_3d_curve"].obs_layout
    for env in envs.values():
        obs = env.reset()
        raw = env.world.observe().reshape(obs.shape[0], -1)
        wl, lay = env.world.layout, env.obs_layout
        g = raw[:, wl["grad_C"]] - raw[:, wl["grad_C0"]]
        basis = env.normal.reshape(-1, 3, 3)
        np.testing.assert_allclose(basis @ basis.transpose(0, 2, 1), np.broadcast_to(np.eye(3), basis.shape), atol=1e-9)
        # the first axis is the gradient's: grad(C - C0) has components (|g|, 0, 0)
        local_g = obs[:, lay["grad_C"]] - obs[:, lay["grad_C0"]]
        np.testing.assert_allclose(local_g[:, 0], np.linalg.norm(g, axis=1), rtol=1e-4)
        np.testing.assert_allclose(local_g[:, 1:], 0.0, atol=1e-5)
        np.testing.assert_allclose(obs[:, lay["grad_norm"]][:, 0], np.linalg.norm(g, axis=1), rtol=1e-5)
        # distances are kept: a neighbour's relative position has the same length in either axes
        rel = raw[:, wl["proximity_rel"]].reshape(len(obs), -1, 3)
        np.testing.assert_allclose(np.linalg.norm(obs[:, lay["proximity_rel"]].reshape(len(obs), -1, 3), axis=-1),
                                   np.linalg.norm(rel, axis=-1), rtol=1e-5, atol=1e-6)
        # the action (1, 0, 0) is a speed of action_scale along the normal
        v = decode_action(np.tile(np.float32([1, 0, 0]), (len(obs), 1)), basis, 12.0)
        np.testing.assert_allclose(v, 12.0 * g / np.linalg.norm(g, axis=1, keepdims=True), rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError, match="needs a 3D world"):
        BoundaryVecEnv("paper_2d_swarm", num_envs=1, frame="local_padded")


@pytest.mark.parametrize("name", sorted(RECIPES))
def test_a_shipped_generalist_is_its_recipe_and_acts_on_every_world_of_its_mixture(name):
    from agents import pretrained

    config = json.loads((pretrained.directory(name) / "config.json").read_text())
    spec = recipe(name)
    assert config["train_mix"] == spec["train_mix"]
    if spec.get("warm_start"):  # it started from the shipped model its recipe names, bit for bit
        base = json.loads((pretrained.directory(spec["warm_start"].partition(":")[2]) / "policy.json").read_text())
        assert (config["warm_start"]["policy"], config["warm_start"]["weights_sha256"]) == (spec["warm_start"], base["weights_sha256"])
    else:
        assert "warm_start" not in config
    assert config["env_kwargs"] == spec["env_kwargs"] and config["total_steps"] == spec["total_steps"]
    assert all(config["hyperparams"].get(k) == v for k, v in spec["hyperparams"].items())
    assert all(config["world_overrides"].get(k) == v for k, v in RECIPES[name]["overrides"].items())
    assert config["train_faults"] == [] and config["env_kwargs"].get("shield") is None  # safe without the shield
    mix = get_mixture(spec["train_mix"])
    for draw in mix.draws:
        n = (draw.sizes or mix.sizes)[0]
        world = World(make_config(draw.scenario, **{**sized_overrides(draw.scenario, n), **draw.overrides}), num_envs=1)
        world.reset(seed=1)
        v = make_any_policy(f"pretrained:{name}", world).act_batch(world.observe())
        assert v.shape == (1, n, world.config.dim) and np.isfinite(v).all()


def test_the_generalists_refuse_worlds_outside_their_layout_by_name():
    flow = World(make_config("gyre_2d", observe_flow=True), num_envs=1)
    with pytest.raises(ValueError, match="flow_velocity"):
        make_any_policy("pretrained:generalist_2d", flow)
    flat = World(make_config("paper_2d_swarm"), num_envs=1)
    with pytest.raises(ValueError, match="generalist_3d"):
        make_any_policy("pretrained:generalist_3d", flat)


def test_normal_control_reads_the_gradient_law_steering_down_the_gradient_inside(capsys):
    from agents.normal_control import main, normal_control

    f = normal_control("gradient-tangent", num_envs=2, steps=40)
    # the gradient law moves against the sign of C - C0 along grad(C - C0): inside (e > 0) it goes down
    assert f["above_share"] > 0 and f["above"] < 0
    assert 0 < f["near_share"] + f["below_share"] + f["above_share"] <= 1 and f["spread"] > 0
    # a random policy's normal velocity spreads far wider than the law's
    assert normal_control("random", num_envs=2, steps=40)["spread"] > 3 * f["spread"]
    with pytest.raises(ValueError, match="reads 2D worlds"):
        normal_control("snake", scenario="paper_3d_surface", steps=2)
    assert main(["snake", "--num-envs", "1"]) == 0
    assert capsys.readouterr().out.count("| snake |") == 1


def test_spacing_reads_the_boundary_length_and_the_policy_s_nearest_distance():
    from agents.spacing import boundary_length, spacing

    # the paper's circle has radius 2 (Section II), so 25 agents have 4 pi / 25 of it each
    world = World(make_config("paper_2d_swarm"), num_envs=2)
    world.reset(seed=0)
    np.testing.assert_allclose(boundary_length(world), 4 * np.pi, rtol=1e-12)
    f = spacing("random", "paper_2d_swarm", num_envs=2, seed=3, separation=0.6, window=5, every=10, max_cycles=20)
    assert f["fair_spacing_min"] == pytest.approx(4 * np.pi / 25) and f["below_separation"] == 1.0
    assert f["below_min_distance"] == 0.0 and 0 < f["nearest_p10"] <= f["nearest_median"]
    # on the gyre the level set's length is the contour's: check it against the blob's own contour
    gyre = World(make_config("gyre_2d"), num_envs=1)
    gyre.reset(seed=1)
    import matplotlib.pyplot as plt

    x0, x1, y0, y1 = gyre.target.view_box()
    xx, yy = np.meshgrid(np.linspace(x0, x1, 801), np.linspace(y0, y1, 401))
    c, _ = gyre.env_field(0).evaluate(np.stack([xx.ravel(), yy.ravel()], -1)[None], gyre.t[:1])
    lines = plt.contour(xx, yy, c[0].reshape(xx.shape), levels=[gyre.target.c0]).allsegs[0]
    plt.close("all")
    length = sum(np.linalg.norm(np.diff(s, axis=0), axis=1).sum() for s in lines)
    np.testing.assert_allclose(boundary_length(gyre), length, rtol=0.03)
    with pytest.raises(ValueError, match="circle and level-set targets.*paper_3d_surface"):
        boundary_length(World(make_config("paper_3d_surface"), num_envs=1))


def test_approach_splits_the_mean_error_by_phase_and_finds_agents_in_a_two_step_cycle(capsys):
    from agents.approach import approach, main, reversing_share

    f = approach("snake", "swarm_n10", num_envs=2)
    # the phases partition the episode, so their parts sum to the benchmark's mean error
    assert sum(f["share"].values()) == pytest.approx(f["mean_error"], rel=1e-9)
    assert f["share"]["0-25"] > f["share"]["second half"] > 0 and f["steps"] == 1000
    assert set(f["off_at"]) == {25, 50, 100, 200} and all(0 <= v <= 10 for v in f["off_at"].values())
    assert approach("random", "swarm_n10", num_envs=2)["mean_error"] > 5 * f["mean_error"]
    # a two-step cycle reverses every step; a straight line never does
    t = np.arange(7)[:, None, None, None]
    cycle = np.concatenate([(t % 2) * 0.1, 0 * t], axis=-1).astype(float)
    line = np.concatenate([t * 0.1, 0 * t], axis=-1).astype(float)
    off = np.ones((6, 1, 1), dtype=bool)
    assert reversing_share(cycle, off) == 1.0 and reversing_share(line, off) == 0.0
    with pytest.raises(ValueError, match="unknown task 'nope'.*swarm_n25"):
        approach("snake", "nope")
    assert main(["snake", "--task", "swarm_n10", "--num-envs", "1"]) == 0
    assert capsys.readouterr().out.count("| snake |") == 1


# the pilots whose seeds' records are not beside their script: the shipped recipes' own folders
_PILOT_RECORDS = {"tune_gyre_spaced": "generalist_2d_stage2", "warm_collision": "generalist_2d_stage1", "warm_hold_3d": "generalist_3d_stage1"}
_COMPARE = Path(__file__).resolve().parents[1] / "docs" / "generalist" / "compare"


@pytest.mark.parametrize("script", sorted(p for p in _COMPARE.glob("*/*.py") if "run_pilot(" in p.read_text()),
                         ids=lambda p: p.stem)
def test_a_pilot_script_still_trains_what_its_records_say_it_trained(script, monkeypatch):
    """Each pilot script, run as ``python NAME.py 0``, calls ``train`` with the mixture, length,
    learning rate, reward terms and starting weights (by SHA-256) of its seed 0's recorded
    ``config.json``: renaming a recipe or a shipped model must not change what a committed script
    trains."""
    import runpy
    import sys

    from agents import pilots
    from agents.warm_start import checked_warm_start

    calls: list[dict] = []
    monkeypatch.setattr(pilots, "train", lambda **kwargs: calls.append(kwargs) or {})  # the training, not the call under test
    monkeypatch.setattr(sys, "argv", [str(script), "0"])
    runpy.run_path(str(script), run_name="__main__")
    (call,) = calls
    folder = _COMPARE.parent / _PILOT_RECORDS[script.stem] if script.stem in _PILOT_RECORDS else script.parent
    config = json.loads((folder / "seed_0" / "config.json").read_text())
    assert call["train_mix"] == config["train_mix"] and call["total_steps"] == config["total_steps"]
    assert call["hyperparams"]["learning_rate"] == config["hyperparams"]["learning_rate"]
    for term in ("w_error", "alive_bonus", "w_collision", "error_scale", "separation_distance"):
        assert call[term] == config["world_overrides"][term], term
    recorded = (config.get("warm_start") or {}).get("weights_sha256")
    assert (checked_warm_start(call.get("warm_start")) or {}).get("weights_sha256") == recorded
