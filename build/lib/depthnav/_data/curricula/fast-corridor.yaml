# Continuation of the fast curriculum's corridor stage: the same settings as curricula/fast.yaml,
# run with `--init <fast run>/checkpoints/latest.pt` when the 500k-step corridor budget of fast.yaml
# ends before its target (as it did for the shipped policy; README, Results).
seed: 1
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
  - name: corridor
    world: corridor
    max_steps: 1000000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
