# curricula/teacher-fast.yaml with teacher-wall.yaml's cap on the generated stage, 2.5 M steps (issue 11,
# 2026-12-17). Measured on the teacher's schedule (bench train_figures, quiet, two turns each): 3,416-3,788 env
# steps/s in all against 2,107-2,153 on PyBullet. Through make train's chain on validation: three teachers in 48.6 min
# against 77.6, the picked teacher as good (83.0% against 81.0%), its students weaker (the student pick 79.0% against
# 89.0%); the cap of 1.2 M and the pick over best_validation and latest (teacher-fast.yaml) came after (issue 39).
extends: ../teacher-fast.yaml
stages:
- name: maze
  world: maze
  sim: fast
  max_steps: 400000
  target: {metric: collision_free_rate, threshold: 0.95, window: 100}
- name: generated
  world: procedural:train
  sim: fast
  generator: {every_episodes: 4}
  max_steps: 2500000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
