"""PPO anchored to its warm start (:mod:`agents.anchored`), and the learning-rate schedule's floor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.vec_env import VecEnvWrapper, VecNormalize
from tiny_ppo import TINY

from agents import train as train_mod
from agents.anchored import AnchoredPPO, WorldWeightedBuffer
from agents.world_mix import Draw, Mixture, WorldMixVecEnv

#: a rate at which a few updates of plain PPO move the tiny policy well away from its start
FAST = {**TINY, "learning_rate": 1e-2, "lr_schedule": "constant"}


def _run(tiny_ppo_run: Path, out: Path, **hp) -> dict[str, torch.Tensor]:
    """The final weights of a 320-step run from ``tiny_ppo_run`` with ``hp`` over :data:`FAST`."""
    train_mod.train("paper_2d_single", total_steps=320, num_envs=2, seed=5, out=str(out), eval_every=10**9,
                    eval_episodes=1, eval_steps=5, progress_bar=False, hyperparams={**FAST, **hp},
                    warm_start=f"ppo:{tiny_ppo_run}@last")
    return load_file(str(out / "last" / "policy.safetensors"))


def _mean_actions(weights: dict[str, torch.Tensor], obs: torch.Tensor) -> torch.Tensor:
    """The actor's mean action of an SB3 MLP policy's ``weights`` (tanh 64 x 64, then action_net)."""
    x = obs
    for layer in (0, 2):
        x = torch.tanh(x @ weights[f"mlp_extractor.policy_net.{layer}.weight"].T + weights[f"mlp_extractor.policy_net.{layer}.bias"])
    return x @ weights["action_net.weight"].T + weights["action_net.bias"]


def test_the_anchor_holds_the_mean_action_near_the_start_where_plain_ppo_moves_away(tiny_ppo_run, tmp_path):
    start = load_file(str(tiny_ppo_run / "last" / "policy.safetensors"))
    obs = torch.as_tensor(np.random.default_rng(0).normal(size=(256, start["mlp_extractor.policy_net.0.weight"].shape[1])),
                          dtype=torch.float32)
    base = _mean_actions(start, obs)
    plain = (_mean_actions(_run(tiny_ppo_run, tmp_path / "plain"), obs) - base).pow(2).sum(-1).mean().item()
    anchored = (_mean_actions(_run(tiny_ppo_run, tmp_path / "anchored", anchor_weight=100.0), obs) - base).pow(2).sum(-1).mean().item()
    assert plain > 1e-3  # the check below is not won by a policy that did not move at all
    assert anchored < plain / 5


def test_the_critic_warm_up_trains_the_critic_and_leaves_the_actor_as_it_started(tiny_ppo_run, tmp_path):
    start = load_file(str(tiny_ppo_run / "last" / "policy.safetensors"))
    warm = _run(tiny_ppo_run, tmp_path / "warm", critic_warmup=10**6)
    plain = _run(tiny_ppo_run, tmp_path / "plain")
    actor = [k for k in start if k.startswith(("mlp_extractor.policy_net", "action_net", "log_std"))]
    critic = [k for k in start if k.startswith(("mlp_extractor.value_net", "value_net"))]
    assert actor and critic
    for k in actor:
        torch.testing.assert_close(warm[k], start[k], rtol=0, atol=0)
    assert any(not torch.equal(warm[k], start[k]) for k in critic)
    assert any(not torch.equal(plain[k], start[k]) for k in actor)  # without the warm-up the actor moves


def test_an_anchored_run_saves_without_its_anchor_and_loads_its_settings(tiny_ppo_run, tmp_path):
    _run(tiny_ppo_run, tmp_path / "run", anchor_weight=2.5, critic_warmup=48)
    model = AnchoredPPO.load(tmp_path / "run" / "model.zip", device="cpu")
    assert (model.anchor_weight, model.critic_warmup) == (2.5, 48)
    assert model.anchor_policy is None  # train.run sets it again from the warm start when it resumes


@pytest.mark.parametrize(("hp", "match"), [
    ({"anchor_weight": -1.0}, "anchor_weight must be a finite number >= 0, got -1.0"),
    ({"anchor_weight": float("nan")}, "anchor_weight must be a finite number >= 0"),
    ({"anchor_weight": "1"}, "anchor_weight must be a finite number >= 0, got '1'"),
    ({"critic_warmup": -5}, r"critic_warmup must be an int >= 0 \(agent-steps\), got -5"),
    ({"critic_warmup": 1.5}, "critic_warmup must be an int >= 0"),
    ({"critic_warmup": True}, "critic_warmup must be an int >= 0"),
    ({"link_order": 1}, "link_order must be True or False, got 1"),
    ({"link_order": True}, "link_order labels the link slots of the 'deepsets' and 'attention' encoders, not of encoder 'mlp'"),
])
def test_bad_anchor_settings_are_refused_by_name(hp, match):
    with pytest.raises(ValueError, match=match):
        train_mod.checked_hyperparams("ppo", {**TINY, **hp})


def test_an_anchor_needs_a_warm_start_and_ppo():
    with pytest.raises(ValueError, match="anchor_weight 1.0 anchors the run to its warm start: give warm_start"):
        train_mod.build_config("paper_2d_single", "ppo", 64, 1, 0, {}, {**TINY, "anchor_weight": 1.0}, None, 10**9, 1, 10**9, 1)
    pytest.importorskip("sb3_contrib")
    with pytest.raises(ValueError, match="anchor_weight, critic_warmup, anchor_by_world are PPO's"):
        train_mod.checked_hyperparams("recurrent_ppo", {"anchor_weight": 1.0})


#: two worlds of two fault kinds on 6-step episodes: a 16-step rollout sees two redraws per slot
_TWO = Mixture("two", (4, 6), (Draw("swarm", "paper_2d_swarm", {"max_cycles": 6}),
                              Draw("moving", "paper_2d_time_varying", {"max_cycles": 6})), ("clean", "lag"), ())
_KWARGS = {"frame": "gradient_log", "action_scale": 12.0}


class _Labels(VecEnvWrapper):
    """Records the mixture's world labels of the observation each step acts on (the test's own
    bookkeeping, before the step and its redraws)."""

    def __init__(self, venv):
        super().__init__(venv)
        self.seen: list[list[str]] = []

    def step_async(self, actions):
        self.seen.append(list(self.venv.kinds_now))
        self.venv.step_async(actions)

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        return self.venv.step_wait()


def _model(env, **kw) -> AnchoredPPO:
    model = AnchoredPPO("MlpPolicy", env, n_steps=16, batch_size=40, n_epochs=2, seed=3, device="cpu", **kw)
    model.set_anchor(model.policy)  # anchored to where it starts
    return model


def test_each_sample_is_anchored_with_the_weight_of_the_world_its_observation_came_from():
    labels = _Labels(WorldMixVecEnv(_TWO, seed=2, env_kwargs=_KWARGS))
    by_world = {"*/lag": 0.5, "moving/*": 2.0}
    model = _model(VecNormalize(labels), anchor_weight=7.0, anchor_by_world=by_world)
    assert isinstance(model.rollout_buffer, WorldWeightedBuffer)
    model.learn(16 * 10)
    weight = {"swarm/clean": 7.0, "swarm/lag": 0.5, "moving/clean": 2.0, "moving/lag": 0.5}  # the first match wins
    expected = np.array([np.repeat([weight[label] for label in step], (4, 6)) for step in labels.seen[-16:]])
    got = model.rollout_buffer.weights.reshape(10, 16).T  # flattened agent-major by SB3's shuffle
    assert len({tuple(step) for step in labels.seen[-16:]}) > 1  # worlds were redrawn inside the rollout
    np.testing.assert_array_equal(got, expected)


def test_a_world_weight_enters_the_loss():
    def moved(by_world):
        model = _model(WorldMixVecEnv(_TWO, seed=2, env_kwargs=_KWARGS), learning_rate=1e-2, anchor_by_world=by_world)
        obs = torch.as_tensor(np.random.default_rng(0).normal(size=(64, *model.observation_space.shape)), dtype=torch.float32)
        start = model.policy.get_distribution(obs).distribution.mean.detach()
        model.learn(16 * 10 * 4)
        return (model.policy.get_distribution(obs).distribution.mean.detach() - start).pow(2).sum(-1).mean().item()

    free, held = moved({"*": 0.0}), moved({"*/clean": 100.0, "*/lag": 100.0})
    assert free > 1e-3
    assert held < free / 5


@pytest.mark.parametrize(("value", "match"), [
    ({}, "anchor_by_world must be None or a non-empty mapping"),
    ([("*/lag", 3.0)], "anchor_by_world must be None or a non-empty mapping"),
    ({"": 3.0}, "a pattern must be a non-empty string such as '\\*/lag', got ''"),
    ({"*/lag": -1.0}, r"anchor_by_world\['\*/lag'\] must be a finite number >= 0, got -1.0"),
    ({"*/lag": "3"}, r"anchor_by_world\['\*/lag'\] must be a finite number >= 0, got '3'"),
])
def test_bad_world_weights_are_refused_by_name(value, match):
    with pytest.raises(ValueError, match=match):
        train_mod.checked_hyperparams("ppo", {**TINY, "anchor_by_world": value})


def test_world_weights_need_a_mixture_and_their_own_buffer():
    from swarm_env.vector import BoundaryVecEnv

    with pytest.raises(ValueError, match="anchor_by_world weighs the worlds of a training mixture .* no world labels"):
        AnchoredPPO("MlpPolicy", BoundaryVecEnv("paper_2d_swarm", num_envs=1), n_steps=16, batch_size=25, anchor_by_world={"*": 1.0})
    with pytest.raises(ValueError, match="keeps its own rollout buffer"):
        AnchoredPPO("MlpPolicy", WorldMixVecEnv(_TWO, seed=0), anchor_by_world={"*": 1.0},
                    rollout_buffer_class=RolloutBuffer)
    with pytest.raises(ValueError, match="anchor_by_world .* anchors the run to its warm start"):
        train_mod.build_config("paper_2d_single", "ppo", 64, 1, 0, {}, {**TINY, "anchor_by_world": {"*": 1.0}}, None,
                               10**9, 1, 10**9, 1)


def test_the_linear_schedule_stops_at_zero_past_the_budget():
    decay = train_mod.LinearDecay(1e-3)
    assert decay(1.0) == pytest.approx(1e-3)
    assert decay(0.25) == pytest.approx(2.5e-4)
    assert decay(-14.0) == 0.0  # a rollout far past a small budget: unclamped, -1.4e-2 (gradient ascent)
