#!/usr/bin/env bash
# HISTORY: the protocol before `swarm-env benchmark` (docs/benchmark); kept so that the tables of
# docs/rl/README.md can be regenerated as they were measured. Current results: swarm-env benchmark.
# Regenerates every table and figure of docs/rl/README.md from the committed models (no training):
#   bash docs/rl/evaluate.sh
# Protocol: 32 held-out episodes of 1000 steps, seed 12345 (training never saw it), start jitter 0.05.
# (The first release's protocol had 8 episodes; on four batches of 8 the snake's own mean error
# ranges over 1.03-1.07% and its tracking error over 0.012-0.031%, wider than the margins the
# targets are about. Step 1b keeps the 8-episode comparison.)
set -euo pipefail
cd "$(dirname "$0")/../.."
P="--episodes 32 --seed 12345 -o start_jitter=0.05"
RL=docs/rl
DS="ppo:$RL/ppo_deepsets"
LEARNED="$DS,$DS+shield,pretrained:deepsets_2d_swarm,pretrained:deepsets_2d_swarm+shield,ppo:$RL/ppo_mlp,ppo:$RL/ppo_mlp+shield,ppo:$RL/mappo_deepsets,ppo:$RL/mappo_deepsets+shield,ppo:$RL/ppo_deepsets_faults,ppo:$RL/ppo_deepsets_faults+shield"
LEARNED="$LEARNED,pretrained:deepsets_2d_faults_memory,pretrained:deepsets_2d_faults_memory+shield"

# 1. the 25-agent swarm of the paper
swarm-env eval --scenario paper_2d_swarm --policies "snake,$LEARNED" $P --out $RL/paper_2d_swarm

# 1b. the first release's protocol: 8 episodes, the same seed
swarm-env eval --scenario paper_2d_swarm --policies "snake,$LEARNED" \
    --episodes 8 --seed 12345 -o start_jitter=0.05 --out $RL/paper_2d_swarm_8 --no-plots

# 2. one policy trained at N = 25, unchanged at other sizes (the start ring keeps the spacing of N = 25)
for n in 10 50 100; do
  r=$(python -c "print(max(0.4, 0.4 * $n / 25))")
  swarm-env eval --scenario paper_2d_swarm --policies "snake,$DS,$DS+shield,ppo:$RL/ppo_mlp,ppo:$RL/ppo_mlp+shield" \
      $P -o n_agents=$n -o start_radius=$r --out $RL/size_$n --no-plots
done

# 3. the four fault scenarios
for f in noisy failures lossy lag; do
  swarm-env eval --scenario paper_2d_swarm_$f \
      --policies "snake,$DS,$DS+shield,ppo:$RL/ppo_deepsets_faults,ppo:$RL/ppo_deepsets_faults+shield,pretrained:deepsets_2d_faults_memory,pretrained:deepsets_2d_faults_memory+shield" \
      $P --out $RL/faults/paper_2d_swarm_$f --no-plots
done

# 4. the paper's information set (observe="paper": C, grad C, C0, links and nearby agents)
swarm-env eval --scenario paper_2d_swarm --policies "snake,pretrained:deepsets_2d_paper_set,pretrained:deepsets_2d_paper_set+shield" \
    $P -o observe=paper \
    --out $RL/paper_set --no-plots

# 5. pictures: the learned swarm beside the snake on one seed; learning curves
python -m agents.side_by_side --scenario paper_2d_swarm --policies "snake,$DS+shield" --seed 12345 \
    -o start_jitter=0.05 --steps 300 --frames 24 --out $RL/side_by_side.gif
python -m agents.curves --runs $RL/ppo_deepsets,$RL/mappo_deepsets --labels "IPPO (local critic)","MAPPO (central critic)" \
    --title "paper_2d_swarm, deepsets encoder, same seed and budget" --out $RL/mappo_vs_ippo.png
python -m agents.curves --runs $RL/ppo_deepsets,$RL/ppo_mlp,$RL/ppo_deepsets_faults,$RL/ppo_deepsets_paper \
    --labels deepsets,mlp,"deepsets + faults","deepsets (paper set)" --out $RL/learning_curves.png

# 6. the summary tables of docs/rl/README.md
python -m agents.summary docs/rl
