# teacher-inverse-goal.yaml with the ranges out to the camera's 6 m (issue 10). With goal_reward the teacher still
# times out in 14 of 17 validation halls: read with --plot (seeds 11, 12) it heads east, meets an obstacle
# 1-2 m short of the east wall, turns to avoid it and keeps turning into a U-turn. In a hall nothing within
# 4 m gives it a heading to come back to; the simulated D455 reads depth to 6 m (camera.max_range_m), so the
# teacher may see as far as the student. One change against teacher-inverse-goal.yaml; run with `--init
# checkpoints/teacher-inverse.pt` (its input layer reads 0.2 m / 6 m = 0.033 where it read 0.05 for "nothing").
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 6.0, last_action: true, range_encoding: inverse_depth}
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
  goal_reward: 100.0
stages:
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 1200000
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
