# The privileged teacher with a progress term (issue 10, step 1, second recipe): PPO with the paper's reward on ground-truth 2-D ranges
# over the camera's 87 deg field (33 rays to 4 m) plus the previous action, into an MLP (FC 256-256).
# No rendering: ~2,700 env steps/s end to end on 2 cores against ~400 for the depth policy.
# Rollout 8192 in minibatches of 512: the maze took the same 336k steps to 95% collision-free as with
# 128 of 4096, at a quarter of the update cost (2,700 against ~700 env steps/s end to end here).
# Settings were chosen on the training worlds only.
extends: ../teacher-wall.yaml
stages:
- name: maze
  world: maze
  max_steps: 400000
  target: {metric: collision_free_rate, threshold: 0.95, window: 100}
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 2500000
  target: {metric: collision_free_rate, threshold: 0.95, window: 200}
ppo: {policy_lr: 0.0003, threads: 1}
task: {motion_reward: 1.0, wall_follow_reward: 0.0}
observation: {range_encoding: distance}
