# A second, longer phase for the wall-following teacher (issue 10): `depthnav train curricula/teacher-wall-long.yaml
# --init checkpoints/teacher-wall.pt`. teacher-wall's 30-episode checks were still 73-80% at its end (2.86 M
# steps) while its entropy kept falling (-1.5 at its pick, -2.5 at the end), and seed 1's best check came at
# 2.46 M: the teacher's timeouts bound every student. This continues on the generated worlds for 2.5 M steps more
# at half the policy learning rate (an annealing phase; the same reward, worlds and checkpoint pick).
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 2500000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {policy_lr: 5.0e-05, threads: 1}
