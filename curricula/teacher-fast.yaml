# Issue 39's candidate teacher for make train: teacher-wall.yaml on the fast backend (docs/fastsim.md: contact by
# the 2-D footprint check, the rollout collected in the workers), the generated stage capped at 1.2 M steps (1.6 M in
# all): ~10 min a teacher alone here against teacher-wall.yaml's 22-30 min on PyBullet. The candidate hands both its
# best_validation.pt and its latest.pt to the teacher pick (TEACHER_FILES). Draws: docs/results.md section 3.
extends: teacher-wall.yaml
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
    max_steps: 1200000
    target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
