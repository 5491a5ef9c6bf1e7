# The paper's method with two changes for a laptop CPU: learning rates 3e-4 / 1e-3 (not 1e-5 / 3e-3) and
# 1,000-step training episodes. `depthnav train curricula/fast.yaml`, then fast-corridor.yaml with --init:
# checkpoints/paper.pt, ~80 min here. It drives (88% collision-free maze episodes) but does not navigate:
# 0 of 200 unseen episodes (docs/results.md). Chosen on maze and corridor only.
seed: 0
ppo:
  rollout_steps: 4096
  minibatch_size: 256
  epochs: 10
  policy_lr: 3.0e-4
  value_lr: 1.0e-3
  entropy_coef: 0.0
task:
  max_episode_steps: 1000
stages:
  - name: maze
    world: maze
    max_steps: 300000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
  - name: corridor
    world: corridor
    max_steps: 500000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
