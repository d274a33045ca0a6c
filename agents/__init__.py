"""Training and evaluation of learned policies against the paper's laws.

| module | what |
| --- | --- |
| :mod:`agents.backends` | the registry: backend name or policy prefix -> backend (``train``, ``load``, ``main``); policy specs (``snake``, ``random``, ``ppo:DIR``, ...) |
| :mod:`agents.runs` | what the backends share: run config, overrides, held-out evaluation, best-checkpoint rule |
| :mod:`agents.metrics` | ``rollout(...)`` and ``summarise(...)``: the evaluation's figures |
| :mod:`agents.evaluate` | ``evaluate(...)``: runs policies on the same seeds; Markdown and CSV tables, PNG plots |
| :mod:`agents.policies` | the SB3 policy and its loader; the observation check of every learned policy |
| :mod:`agents.train` | the ``sb3`` backend: PPO (default) or SAC on :class:`swarm_env.vector.BoundaryVecEnv` with a shared policy |
| :mod:`agents.rllib_train`, :mod:`agents.benchmarl_train` | the ``rllib`` and ``benchmarl`` backends (their extras) |

Layers, bottom up (no module imports one above it, ``tests/test_layers.py``): ``metrics``,
``runs``, ``policies``, the backends' modules, ``backends``, ``evaluate``.
``from agents.train import train`` and ``from agents.evaluate import evaluate``; importing
:mod:`agents` itself imports neither torch nor SB3.
"""

from __future__ import annotations
