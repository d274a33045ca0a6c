# BenchMARL task swarm_env/split_merge_2d: the SB3 harness's training setup (agents.train)
defaults:
  - swarm_env_split_merge_2d_config
  - _self_

max_steps: 300
frame: gradient
action_scale: 8.0
overrides:
  start_jitter: 0.2
  w_progress: 0.1
