"""Training and evaluation of learned policies against the paper's laws.

| module | what |
| --- | --- |
| :mod:`agents.policies` | policy specs (``snake``, ``random``, ``ppo:DIR``, ...) and the learned-policy loader |
| :mod:`agents.evaluate` | ``evaluate(...)``: runs policies on the same seeds; metrics, Markdown and CSV tables, PNG plots |
| :mod:`agents.train` | ``train(...)``: PPO (default) or SAC on :class:`swarm_env.vector.BoundaryVecEnv` with a shared policy |

``from agents.train import train`` and ``from agents.evaluate import evaluate``; importing
:mod:`agents` itself imports neither torch nor SB3.
"""

from __future__ import annotations
