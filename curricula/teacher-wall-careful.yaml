# teacher-wall-bold.yaml with twice the paper's collision penalty instead of half (issue 10): task.collision_penalty
# -200. The students' collisions are bounded by their teacher's: teacher-wall collides in 5.5% of 400 training and
# 6.5% of 200 validation episodes (bricks and boxes near the walls it follows), and its students in 7-12%; the bar
# is 5%. Half the penalty gave 5.5% on the 200. One change against teacher-wall-bold.yaml (the same init, LR, stage
# and checkpoint pick); the evaluation's collision rule is unchanged.
# Run: `depthnav train curricula/teacher-wall-careful.yaml --init checkpoints/teacher-wall.pt`.
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: true, range_encoding: inverse_depth}
network: {fc1: 256, fc2: 256}
ppo:
  rollout_steps: 8192
  minibatch_size: 512
  epochs: 10
  policy_lr: 5.0e-5  # teacher-wall.yaml: 1e-4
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
  collision_penalty: -200.0  # the paper's -100 (teacher-wall)
  motion_reward: 0.0
  wall_follow_reward: 1.0
  wall_follow_m: 0.4
stages:
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 1200000  # teacher-wall-bold was stopped at 1.15 M
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
