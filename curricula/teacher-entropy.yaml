# teacher-progress-only.yaml with an entropy bonus (issue 10, step 1). Every teacher so far collapsed its action
# std (entropy 0.3 -> -3 over 2.5 M steps) while its validation success stayed at 20-40% from 0.5 M steps on;
# in halls the progress-only teacher laps the hall ~1 m off the east wall and never tries the 0.6 m goal strip.
# 0.01 x the Gaussian entropy of the pre-squash actions (advantages are normalized per minibatch, so the policy
# loss is of order 1): the usual PPO value, not tuned. Same budget and checkpoint pick as teacher-lr.
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: true}
network: {fc1: 256, fc2: 256}
ppo:
  rollout_steps: 8192
  minibatch_size: 512
  epochs: 10
  entropy_coef: 0.01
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
