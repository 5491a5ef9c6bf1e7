# teacher-progress.yaml with a third of its policy learning rate and the kept policy chosen on validation (issue 10, step 1: a teacher that
# stops colliding). Its PPO late in the run clipped 25-30% of samples per update with approx KL 0.03 and its
# success on validation swung 10-17 points between checkpoints. Chosen on the training worlds' PPO statistics.
# The privileged teacher with a progress term (issue 10, step 1, second recipe): PPO with the paper's reward on ground-truth 2-D ranges
# over the camera's 87 deg field (33 rays to 4 m) plus the previous action, into an MLP (FC 256-256).
# No rendering: ~2,700 env steps/s end to end on 2 cores against ~400 for the depth policy.
# Rollout 8192 in minibatches of 512: the maze took the same 336k steps to 95% collision-free as with
# 128 of 4096, at a quarter of the update cost (2,700 against ~700 env steps/s end to end here).
# Settings were chosen on the training worlds only.
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: true}
network: {fc1: 256, fc2: 256}
ppo:
  rollout_steps: 8192
  minibatch_size: 512
  epochs: 10
  policy_lr: 1.0e-4  # teacher-progress.yaml: 3e-4 clipped 25-30% of samples per update late in the run (approx KL 0.03)
  value_lr: 1.0e-3
  envs_per_worker: 16
  threads: 1  # a 256-wide MLP's update gains nothing from a second thread; on a busy machine 2 threads made it 15x slower
task:
  max_episode_steps: 1000
  # teacher.yaml's policy learned to shuttle: 52-60% of validation episodes timed out driving back and forth
  # along one corridor (the roaming reward does not care which way it goes). 50 per metre of shortest-path
  # progress (1.1 per step at full speed, against at most 2.2 for motion) makes turning back cost; training
  # episodes end at the goal (bootstrapped). The policy still never sees the goal. One value, not tuned.
  progress_reward: 50.0
stages:
  - name: maze
    world: maze
    max_steps: 400000
    target: {metric: collision_free_rate, threshold: 0.95, window: 100}
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 2500000
    # kept: best_validation.pt, the best of 30 validation episodes every 20 updates (164k steps), not the best
    # rolling return on training worlds (teacher-progress's best.pt and latest.pt differed by 5-17 points)
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
