# PPO fine-tuning of the shipped student on its teacher's own reward (issue 10, step 3): curricula/finetune-
# asymmetric.yaml paid progress and a goal bonus only, while the student imitates a teacher paid for wall following
# too, so the fine-tuning pulled it towards another task; here the reward is teacher-wall.yaml's (progress 50 a
# metre, wall following 1.0 at 0.4 m, collision -100, no motion term). The asymmetric critic (an MLP on the
# teacher's observation) is kept, and the actor LR is 5x the paper's 1e-5, at which 250k steps did not move the
# student. Run: `depthnav train curricula/finetune-wall.yaml --init checkpoints/student-wall-seed1.pt`.
extends: ../fast.yaml
stages:
- name: finetune
  world: procedural:train
  sim: fast
  generator: {every_episodes: 4}
  max_steps: 1000000
  target: {metric: validation_success, threshold: 1.0, episodes: 30, every_updates: 10, time_limit_s: 180}
ppo: {epochs: 4, policy_lr: 5.0e-05, envs_per_worker: 8, threads: 1, critic: privileged, critic_warmup_updates: 5}
preprocess: {encoding: log}
task: {motion_reward: 0.0, progress_reward: 50.0, wall_follow_reward: 1.0}
observation: {range_encoding: inverse_depth}
