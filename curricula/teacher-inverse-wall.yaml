# A second phase for teacher-inverse with a wall-following shaping term (issue 10): run with `depthnav train
# curricula/teacher-inverse-wall.yaml --init checkpoints/teacher-inverse.pt`. Plotted on validation, teacher-inverse
# laps a hall 1-1.5 m off its walls and turns back 1.5 m short of the east wall, so it never enters the goal strip
# (0.6 m deep); a goal bonus, hall-heavy worlds, 6 m ranges and heading memory did not change that. This pays
# driving along any wall at 0.4 m (task.wall_follow_reward: 0.5 per step at full speed, against progress's 1.1),
# the memoryless hand rule. The worlds, encoding, reward and checkpoint pick of teacher-inverse-goal.yaml's phase
# without the goal bonus; 1.2 M steps.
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
  threads: 1  # a 256-wide MLP's update gains nothing from a second thread; on a busy machine 2 threads made it 15x slower
task:
  max_episode_steps: 1000
  # teacher.yaml's policy learned to shuttle: 52-60% of validation episodes timed out driving back and forth
  # along one corridor (the roaming reward does not care which way it goes). 50 per metre of shortest-path
  # progress (1.1 per step at full speed, against at most 2.2 for motion) makes turning back cost; training
  # episodes end at the goal (bootstrapped). The policy still never sees the goal. One value, not tuned.
  progress_reward: 50.0
  motion_reward: 0.0
  wall_follow_reward: 0.5
  wall_follow_m: 0.4
stages:
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 1200000
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
