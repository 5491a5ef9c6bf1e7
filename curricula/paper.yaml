# The paper's own run (pure PPO from depth): Table 1's values, world 1 (maze) then world 2 (corridor with
# obstacles), each stage from the previous one's weights, a stage ending at its target (95% of the last 100
# episodes collision-free) or its budget; episodes up to 15,000 steps. `make train-paper`. Hours here: the
# paper's policy learning rate (1e-5) barely moves in the maze in 37k steps (docs/results.md, hyperparameters).
seed: 0
ppo:
  gamma: 0.99
  gae_lambda: 0.95
  clip: 0.2
  epochs: 10
  rollout_steps: 4096
  minibatch_size: 256
  policy_lr: 1.0e-5
  value_lr: 3.0e-3
  max_grad_norm: 0.4
  entropy_coef: 0.0
  adam_eps: 1.0e-5
task:
  collision_penalty: -100.0
  max_episode_steps: 15000
stages:
  - name: maze
    world: maze
    max_episodes: 1500
    max_steps: 3000000
    target: {metric: collision_free_rate, threshold: 0.95, window: 100}
  - name: corridor
    world: corridor
    max_episodes: 1500
    max_steps: 3000000
    target: {metric: collision_free_rate, threshold: 0.95, window: 100}
