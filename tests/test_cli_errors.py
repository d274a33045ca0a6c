"""Bad command lines exit like argparse (code 2, the flag named) before any work or any file,
and a learned policy rejects observations that do not fit the run it was trained on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents import evaluate as evaluate_mod
from agents import train as train_mod
from agents.policies import LearnedPolicy, load_policy
from swarm_cli import main
from swarm_env import World, make_config

# small enough that the old code, which ran these, stayed fast too
DEMO = ["demo", "--policy", "random", "--steps", "6", "--frames", "3"]
TRAIN = ["train", "--num-envs", "1", "--total-steps", "80", "--eval-episodes", "1", "--eval-steps", "5"]
TRAIN += ["--hp", "n_steps=16", "--hp", "batch_size=80", "-o", "n_agents=5", "--no-progress-bar"]
EVAL = ["eval", "--policies", "random", "--episodes", "1", "--steps", "5", "--no-plots"]


def _never(*args, **kwargs):
    raise AssertionError("the work started: the command line should have been rejected first")


def _rejected(argv: list[str], flag: str, capsys, tmp_path) -> str:
    """Run ``swarm-env argv``; assert exit code 2, ``flag`` in the message and no file written."""
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}:" in err, err
    assert "Traceback" not in err
    assert list(tmp_path.rglob("*")) == [], "files were written"
    return err


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty output directory, also the working directory (so default outputs land here)."""
    out = tmp_path / "work"
    out.mkdir()
    monkeypatch.chdir(out)
    return out


# ---------------------------------------------------------------------------- demo
@pytest.mark.parametrize(
    "extra,flag,expected",
    [
        (["--frames", "0"], "--frames", "positive int"),
        (["--frames", "-1"], "--frames", "positive int"),
        (["--steps", "-5"], "--steps", "non-negative int"),
        (["--seed", "-1"], "--seed", "non-negative int"),
        (["--out", "sub/x.txt"], "--out", "png"),
        (["--out", "sub/x.gif"], "--out", "GIF"),
        (["--policy", "bogus"], "--policy", "snake"),
    ],
)
def test_demo_rejects(extra, flag, expected, capsys, workdir):
    err = _rejected(DEMO + extra, flag, capsys, workdir)
    assert expected in err


# ---------------------------------------------------------------------------- train
@pytest.mark.parametrize(
    "extra,flag",
    [
        (["--eval-episodes", "0"], "--eval-episodes"),
        (["--num-envs", "0"], "--num-envs"),
        (["--total-steps", "-5"], "--total-steps"),
        (["--eval-steps", "0"], "--eval-steps"),
        (["--eval-every", "0"], "--eval-every"),
        (["--checkpoint-every", "-1"], "--checkpoint-every"),
        (["--threads", "0"], "--threads"),
        (["--seed", "-1"], "--seed"),
        (["--action-scale", "nan"], "--action-scale"),
        (["--action-power", "0.5"], "--action-power"),
        (["--action-power", "inf"], "--action-power"),
        (["--shield", "0.5"], "--shield"),
        (["--shield", "nan"], "--shield"),
        (["--closing-penalty", "0"], "--closing-penalty"),
        (["--closing-penalty", "nan"], "--closing-penalty"),
        (["--resume", "/nonexistent/run"], "--resume"),
        (["--warm-start", "runs/ppo"], "--warm-start"),
        (["--warm-start", "pretrained:nope"], "--warm-start"),
        (["--warm-start", "ppo:/nonexistent/run"], "--warm-start"),
        (["--algo", "sac", "--warm-start", "pretrained:generalist_2d"], "--warm-start"),
        (["--hp", "n_stepz=3"], "--hp"),
        (["--hp", "n_steps"], "--hp"),
        (["--hp", "encoder=foo"], "--hp"),
        (["--hp", "log_std_final=0"], "--hp"),
        (["--algo", "recurrent_ppo", "--hp", "critic=central"], "--hp"),
        (["--algo", "recurrent_ppo", "--hp", "lstm_hidden_size=0"], "--hp"),
        (["-o", "n_agents=0"], "--override"),
        (["--eval-override", "start_jitter=-1"], "--eval-override"),
        (["--backend", "rllib", "--total-steps", "-5"], "--total-steps"),
        (["--backend", "tf-agents"], "--backend"),
    ],
)
def test_train_rejects(extra, flag, capsys, workdir, monkeypatch):
    monkeypatch.setattr(train_mod, "train", _never)
    _rejected(TRAIN + ["--out", str(workdir / "run"), *extra], flag, capsys, workdir)


def test_train_resume_needs_a_run(capsys, workdir, monkeypatch, tmp_path_factory):
    monkeypatch.setattr(train_mod, "train", _never)
    empty = tmp_path_factory.mktemp("not_a_run")
    err = _rejected(TRAIN + ["--resume", str(empty)], "--resume", capsys, workdir)
    assert "config.json" in err
    (empty / "config.json").write_text("{}")
    err = _rejected(TRAIN + ["--resume", str(empty)], "--resume", capsys, workdir)
    assert "nothing to resume" in err


def test_train_function_checks_counts_before_writing(tmp_path):
    for kwargs in ({"num_envs": 0}, {"eval_episodes": 0}, {"total_steps": -5}, {"seed": -1}):
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            train_mod.train(out=tmp_path / "run", progress_bar=False, **{"total_steps": 80, **kwargs})
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(FileNotFoundError, match="config.json"):
        train_mod.train(total_steps=80, resume=empty, progress_bar=False)
    assert list(tmp_path.rglob("*")) == [empty]


# ---------------------------------------------------------------------------- eval, bench
@pytest.mark.parametrize(
    "extra,flag",
    [
        (["--steps", "-3"], "--steps"),
        (["--steps", "0"], "--steps"),
        (["--episodes", "0"], "--episodes"),
        (["--seed", "-2"], "--seed"),
        (["--threads", "0"], "--threads"),
        (["--policies", "ppo:/nonexistent/run"], "--policies"),
        (["--policies", "random,snek"], "--policies"),
        (["--policies", ","], "--policies"),
        (["-o", "bogus=1"], "--override"),
    ],
)
def test_eval_rejects(extra, flag, capsys, workdir, monkeypatch):
    monkeypatch.setattr(evaluate_mod, "evaluate", _never)
    _rejected(EVAL + ["--out", str(workdir / "cmp"), *extra], flag, capsys, workdir)


def test_evaluate_function_rejects_a_negative_step_count():
    with pytest.raises(ValueError, match="steps must be a positive int"):
        evaluate_mod.evaluate("paper_2d_swarm", ["random"], episodes=1, steps=-3)


@pytest.mark.parametrize("value", ["0", "-2"])
def test_bench_rejects_repeats(value, capsys, workdir, monkeypatch):
    import benchmarks.bench

    monkeypatch.setattr(benchmarks.bench, "run", _never)
    _rejected(["bench", "--quick", "--skip-ppo", "--repeats", value, "--out", "bench.json"], "--repeats", capsys, workdir)


# ---------------------------------------------------------------------------- learned policies
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A PPO run of 80 agent-steps (one rollout): enough to load, not to be any good."""
    out = tmp_path_factory.mktemp("tiny_run")
    train_mod.train(
        "paper_2d_swarm",
        total_steps=80,
        num_envs=1,
        out=out,
        hyperparams={"n_steps": 16, "batch_size": 80, "n_epochs": 1},
        eval_every=10**9,
        eval_episodes=1,
        eval_steps=5,
        checkpoint_every=10**9,
        progress_bar=False,
        n_agents=5,
    )
    return out


def _world(scenario: str = "paper_2d_swarm", **overrides) -> World:
    world = World(make_config(scenario, **overrides), num_envs=1)  # the run has 5 agents; the layout does not depend on it
    world.reset(seed=0)
    return world


def test_learned_policy_checks_its_observations(tiny_run):
    world = _world()
    policy = load_policy(tiny_run, world.layout)
    obs = world.observe()
    assert policy.act_batch(obs).shape == (1, 25, 2)  # valid input as before
    with pytest.raises(ValueError, match=r"end in size 34 \(the env's layout\), got shape \(1, 25, 50\)"):
        policy.act_batch(np.concatenate([obs, np.ones((1, 25, 16), np.float32)], axis=-1))
    with pytest.raises(ValueError, match=r"end in size 34 \(the env's layout\), got shape \(1, 25, 33\)"):
        policy.act_batch(obs[..., :33])
    for bad in (np.nan, np.inf):
        broken = obs.copy()
        broken[0, 2, 1] = bad
        with pytest.raises(ValueError, match=r"must be finite.*index \(0, 2, 1\)"):
            policy.act_batch(broken)
    with pytest.raises(ValueError, match="real numbers"):
        policy.act_batch(obs.astype(str))


def test_learned_policy_on_another_layout_fails_at_load_time(tiny_run):
    three_d = _world("paper_3d_surface")
    with pytest.raises(ValueError, match=r"trained on 'paper_2d_swarm'.*size 34.*size 84"):
        load_policy(tiny_run, three_d.layout)
    paper_set = _world("paper_2d_swarm", observe="paper")  # no grad_C0: another layout in every frame
    with pytest.raises(ValueError, match="trained on 'paper_2d_swarm'.*gradient frame"):
        load_policy(tiny_run, paper_set.layout)
    # another scenario with the same layout is fine (generalisation tests), and so is one whose
    # world layout differs only in what the frame drops (message ages: the fault scenario)
    load_policy(tiny_run, _world("random_field_2d").layout)
    load_policy(tiny_run, _world("paper_2d_swarm_lossy").layout)


def test_learned_policy_checks_the_layout_against_the_model(tiny_run):
    model = load_policy(tiny_run, _world().layout).model
    with pytest.raises(ValueError, match="gradient frame is 2D only"):
        LearnedPolicy(model, _world("paper_3d_surface").layout, frame="gradient", action_scale=8.0)
    with pytest.raises(ValueError, match=r"model takes observations of shape \(36,\).*gives 34"):
        LearnedPolicy(model, _world().layout, frame="world", action_scale=8.0)
    with pytest.raises(ValueError, match="frame must be one of"):
        LearnedPolicy(model, _world().layout, frame="polar", action_scale=8.0)


@pytest.mark.parametrize("extra", [
    ["--recipe", "generalist_2d_base", "--warm-start", "pretrained:generalist_3d_base"],  # a recipe from a random draw
    ["--recipe", "generalist_3d_stage1", "--warm-start", "ppo:/nonexistent/run@last"],
])
def test_a_recipe_takes_another_warm_start_only_in_place_of_its_own(extra, capsys, workdir, monkeypatch):
    monkeypatch.setattr(train_mod, "train", _never)
    _rejected(["train", "--out", str(workdir / "run"), *extra], "--warm-start", capsys, workdir)



def test_a_resumed_run_refuses_a_warm_start(capsys, workdir, monkeypatch):
    monkeypatch.setattr(train_mod, "train", _never)
    run = Path(__file__).resolve().parents[1] / "docs" / "generalist" / "generalist_2d_stage2" / "seed_0"
    _rejected(TRAIN + ["--resume", str(run), "--warm-start", "pretrained:generalist_2d"], "--warm-start", capsys, workdir)
