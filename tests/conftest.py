"""Fixtures shared by several test modules."""

from __future__ import annotations

from pathlib import Path

import pytest
from tiny_ppo import TINY


@pytest.fixture(scope="session")
def tiny_ppo_run(tmp_path_factory) -> Path:
    """A tiny PPO run on ``paper_2d_single`` (MLP encoder, observations normalised, :data:`tiny_ppo.TINY`),
    trained once for the session: the warm start of ``test_warm_start`` and ``test_anchored``."""
    from agents import train as train_mod

    run = tmp_path_factory.mktemp("tiny_ppo") / "run"
    train_mod.train("paper_2d_single", total_steps=64, num_envs=2, seed=3, out=str(run), eval_every=10**9,
                    eval_episodes=1, eval_steps=5, progress_bar=False, hyperparams=TINY)
    return run
