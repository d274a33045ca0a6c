"""PPO anchored to its warm start (:mod:`agents.anchored`), and the learning-rate schedule's floor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file
from tiny_ppo import TINY

from agents import train as train_mod
from agents.anchored import AnchoredPPO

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
    with pytest.raises(ValueError, match="anchor_weight, critic_warmup are PPO's"):
        train_mod.checked_hyperparams("recurrent_ppo", {"anchor_weight": 1.0})


def test_the_linear_schedule_stops_at_zero_past_the_budget():
    decay = train_mod.LinearDecay(1e-3)
    assert decay(1.0) == pytest.approx(1e-3)
    assert decay(0.25) == pytest.approx(2.5e-4)
    assert decay(-14.0) == 0.0  # a rollout far past a small budget: unclamped, -1.4e-2 (gradient ascent)
