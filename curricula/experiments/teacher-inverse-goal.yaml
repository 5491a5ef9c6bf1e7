# A second phase for teacher-inverse with teacher-goal.yaml's goal bonus (issue 10): run with `depthnav train
# curricula/teacher-inverse-goal.yaml --init checkpoints/teacher-inverse.pt`. The worlds, encoding, reward and
# checkpoint pick of teacher-inverse's generated stage, plus `goal_reward: 100` (see teacher-goal.yaml), 1.2 M steps:
# teacher-inverse-halls.yaml, the same phase with halls and rooms drawn twice as often instead, is the control.
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 1200000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {threads: 1}
task: {goal_reward: 100.0, wall_follow_reward: 0.0}
