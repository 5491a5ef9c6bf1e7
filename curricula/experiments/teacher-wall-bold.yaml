# teacher-wall-long.yaml with half the collision penalty (issue 10): task.collision_penalty -50 instead of the paper's
# -100. teacher-wall's loop and rooms timeouts are U-turns before a 0.55-0.8 m gap beside an obstacle, where the
# depth rule leaves the centre line about 8 cm either way: with its own sampling noise in training, entering such a
# gap costs more in expected penalty than the progress beyond it pays, so it learned to turn back. One change to
# teacher-wall-long.yaml (the control: same weights, LR, steps and checkpoint pick); the evaluation's collision rule
# is unchanged. Run: `depthnav train curricula/teacher-wall-bold.yaml --init checkpoints/teacher-wall.pt`.
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 2500000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {policy_lr: 5.0e-05, threads: 1}
task: {collision_penalty: -50.0}
