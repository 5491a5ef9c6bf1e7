# curricula/teacher-wall.yaml on denser training worlds (issue 10): obstacles_per_10m2 2.0 instead of 1.2 (halls
# 1.5 times that), so that more episodes meet a gap of 0.55-0.8 m beside an obstacle. Read with --plot, teacher-wall's
# loop timeouts are U-turns at such gaps (validation seeds 8, 19, 24), which the depth rule leaves about 8 cm of
# slack to thread. The validation and test splits keep the default 1.2. One change; the same stages, budget, pick.
extends: ../teacher-wall.yaml
stages:
- name: maze
  world: maze
  max_steps: 400000
  target: {metric: collision_free_rate, threshold: 0.95, window: 100}
- name: generated
  world: procedural:train
  generator: {every_episodes: 4, obstacles_per_10m2: 2.0}
  max_steps: 2500000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {threads: 1}
