# teacher-wall.yaml on the fast backend (issue 11): the same task, rewards, schedule and checkpoint pick; contact by
# the 2-D footprint check (agrees with PyBullet on 10,000 poses except within 5 mm of touching) and the rollout
# collected in the workers. Measured on the teacher's schedule (bench train_figures, quiet, two turns each): 3,416-3,788
# env steps/s in all against 2,107-2,153 on PyBullet (collection 8,721-8,984 against 3,380-3,484). Checked through
# make train's chain on validation (checkpoints/runs/teacher-wall-fast-2026-12-17/): three teachers in 48.6 min against
# 77.6, the picked teacher as good (83.0% against 81.0%), but its students weaker (the student pick 79.0% against
# 89.0%, all eight candidates below the PyBullet teacher's), so `make train` keeps teacher-wall.yaml.
# teacher-inverse.yaml with the wall-following shaping term from the start (issue 10): task.wall_follow_reward 1.0
# per step at full speed within a tent 0.2-0.6 m from the nearest wall, peaking at 0.4 m (against progress's 1.1).
# As a second phase on teacher-inverse (curricula/teacher-inverse-wall.yaml, 1.2 M steps) the term changed nothing
# in halls: that policy's entropy had fallen from 1.8 to -2.3, and it laps a hall 1 m off the walls, where the
# tent pays nothing, so it never found the pay. One change; the same stages, budget and checkpoint pick.
extends: ../teacher-wall.yaml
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
