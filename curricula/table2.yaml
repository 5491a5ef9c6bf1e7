# curricula/fast.yaml on the fast backend (sim: fast in every stage): the base of sweeps/table2.yaml.
# fast.yaml's own notes: a tuned curriculum for a laptop CPU: the paper's PPO (Table 1) except for the learning rates
# (policy 3e-4 instead of 1e-5, value 1e-3 instead of 3e-3) and 1,000-step training episodes
# (100 s of driving instead of 1,500 s, so that episodes end often enough to judge a stage).
# Same worlds, same order, each stage from the previous one's weights. Settings were chosen on
# maze and corridor only; the unseen world is never used here.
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
    sim: fast
    max_steps: 300000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
  - name: corridor
    world: corridor
    sim: fast
    max_steps: 500000
    target: {metric: collision_free_rate, threshold: 0.95, window: 50}
