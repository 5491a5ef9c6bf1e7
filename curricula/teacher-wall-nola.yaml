# teacher-wall.yaml without the last action in the teacher's input (issue 10): observation.last_action false. The
# camera does not see the last command and the depth student has no such input, yet both wall teachers lean on it.
# With it frozen at zero (a probe on the 60 validation episodes), teacher-wall falls from 83.3% to 61.7% and its
# seed 1 from 78.3% to 20.0% (71.7% collisions); the student of seed 1 could not imitate it (loss 0.015-0.034
# against 0.008-0.011, checks 33-53%). A teacher that sees only what the student sees can be imitated exactly.
# One change to teacher-wall.yaml (the same stages, budget, reward and checkpoint pick).
seed: 0
observation: {kind: ranges, rays: 33, fov_deg: 87.0, max_range_m: 4.0, last_action: false, range_encoding: inverse_depth}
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
