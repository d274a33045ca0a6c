"""The tiny PPO settings of the warm-start tests (``test_warm_start``, ``test_anchored``): an MLP
policy on ``paper_2d_single``, a few updates a run. ``conftest.tiny_ppo_run`` trains the one run
both start from."""

TINY = {"n_steps": 16, "batch_size": 32, "encoder": "mlp"}
