# BenchMARL task swarm_env/paper_3d_deforming: the SB3 harness's training setup (agents.train)
defaults:
  - swarm_env_paper_3d_deforming_config
  - _self_

max_steps: 300
frame: world
action_scale: 8.0
overrides:
  start_jitter: 0.2
  w_progress: 0.1
