# make train's teacher: PPO on 33 privileged inverse-depth ranges over the camera's field plus the last action
# (MLP 256-256), the paper's reward plus shortest-path progress and a wall-following term; maze, then generated
# training worlds. 22-30 min here; kept: best_validation.pt (30 validation episodes every 20 updates).
# checkpoints/teacher-wall.pt (seed 0): 81.0% of 200 validation episodes (docs/results.md).
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: true, range_encoding: inverse_depth}
network: {fc1: 256, fc2: 256}
ppo:
  rollout_steps: 8192
  minibatch_size: 512
  epochs: 10
  policy_lr: 1.0e-4  # teacher-progress.yaml: 3e-4 clipped 25-30% of samples per update late in the run (approx KL 0.03)
  value_lr: 1.0e-3
  envs_per_worker: 16
  threads: 2  # actor and critic on a thread each (ppo.py): the weights of one thread, 1.4x faster with both cores free
task:
  max_episode_steps: 1000
  # teacher.yaml's policy learned to shuttle: 52-60% of validation episodes timed out driving back and forth
  # along one corridor (the roaming reward does not care which way it goes). 50 per metre of shortest-path
  # progress (1.1 per step at full speed, against at most 2.2 for motion) makes turning back cost; training
  # episodes end at the goal (bootstrapped). The policy still never sees the goal. One value, not tuned.
  progress_reward: 50.0
  motion_reward: 0.0
  wall_follow_reward: 1.0
  wall_follow_m: 0.4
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
