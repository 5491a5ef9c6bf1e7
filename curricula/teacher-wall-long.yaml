# A second, longer phase for the wall-following teacher (issue 10): `depthnav train curricula/teacher-wall-long.yaml
# --init checkpoints/teacher-wall.pt`. teacher-wall's 30-episode checks were still 73-80% at its end (2.86 M
# steps) while its entropy kept falling (-1.5 at its pick, -2.5 at the end), and seed 1's best check came at
# 2.46 M: the teacher's timeouts bound every student. This continues on the generated worlds for 2.5 M steps more
# at half the policy learning rate (an annealing phase; the same reward, worlds and checkpoint pick).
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
  motion_reward: 0.0
  wall_follow_reward: 1.0
  wall_follow_m: 0.4
stages:
  - name: generated
    world: procedural:train
    generator: {every_episodes: 4}
    max_steps: 2500000
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
