# A second phase for teacher-inverse (issue 10): run with `depthnav train curricula/teacher-inverse-halls.yaml
# --init checkpoints/teacher-inverse.pt`. On validation, teacher-inverse reaches the goal in 12/12 routes and 13/15
# loops but only 9/16 rooms and 3/17 halls, all timeouts: in a hall it circles round obstacle clusters in the
# middle or laps 1-1.5 m off the walls, never crossing to the goal strip along the east wall. This phase trains
# on generated worlds drawn two halls and two rooms to each loop and route, the same encoding, reward and
# checkpoint pick (30 validation episodes, all families, every 20 updates).
extends: ../teacher-wall.yaml
stages:
- name: generated-halls-rooms
  world: procedural:train
  generator:
    every_episodes: 4
    families: [hall, hall, rooms, rooms, loop, route]
  max_steps: 1200000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {threads: 1}
task: {wall_follow_reward: 0.0}
