# teacher-wall.yaml with temporal context (issue 10): the ranges of steps t, t-5, t-10, t-15 (1.5 s, newest
# first) stacked, as curricula/teacher-history.yaml did before wall following. Why: teacher-wall's timeouts are
# U-turns at 0.55-0.8 m gaps beside obstacles and circling in halls; an obstacle being passed leaves the 87 deg
# field while it is still beside the robot, and a memoryless policy cannot know it is clear. teacher-history,
# on the progress reward, had cut timeouts (21.7% against 36.7%). One change; the same stages, budget and pick.
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: true, range_encoding: inverse_depth,
              history: 4, history_stride: 5}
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
