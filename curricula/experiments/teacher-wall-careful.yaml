# teacher-wall-bold.yaml with twice the paper's collision penalty instead of half (issue 10): task.collision_penalty
# -200. The students' collisions are bounded by their teacher's: teacher-wall collides in 5.5% of 400 training and
# 6.5% of 200 validation episodes (bricks and boxes near the walls it follows), and its students in 7-12%; the bar
# is 5%. Half the penalty gave 5.5% on the 200. One change against teacher-wall-bold.yaml (the same init, LR, stage
# and checkpoint pick); the evaluation's collision rule is unchanged.
# Run: `depthnav train curricula/teacher-wall-careful.yaml --init checkpoints/teacher-wall.pt`.
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 1200000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {policy_lr: 5.0e-05, threads: 1}
task: {collision_penalty: -200.0}
