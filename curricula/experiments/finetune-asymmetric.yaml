# PPO fine-tuning of the distilled student with an asymmetric critic (issue 10, steps 3 and the +- critic row):
# `depthnav train curricula/finetune-asymmetric.yaml --init checkpoints/student-wall-seed1.pt`. The actor is the student's
# CNN on its log-grayscale frames; the critic (`ppo.critic: privileged`) is an MLP on the teacher's observation
# (33 map ranges over the camera's field as inverse depth, and the last action), so the value is learnt from
# what decides it: finetune.yaml's CNN critic started blind and 123k steps did not improve the student. The
# first 5 updates fit the critic alone. The teacher's reward (collision -100, 50 per metre of shortest-path
# progress, 100 at the goal): training signals only, the actor never sees the map or the goal. The paper's
# actor learning rate (1e-5: the actor already drives). Kept: best_validation.pt, 30 validation episodes every
# 10 updates.
extends: ../fast.yaml
stages:
- name: finetune
  world: procedural:train
  sim: fast
  generator: {every_episodes: 4}
  max_steps: 250000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 10, time_limit_s: 180}
ppo: {epochs: 4, policy_lr: 1.0e-05, envs_per_worker: 8, threads: 1, critic: privileged, critic_warmup_updates: 5}
preprocess: {encoding: log}
task: {motion_reward: 0.0, progress_reward: 50.0, goal_reward: 100.0}
observation: {range_encoding: inverse_depth}
