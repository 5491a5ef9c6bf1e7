# The pointgoal teacher (issue 36): teacher-wall.yaml's ranges teacher (33 inverse-depth ranges over the camera's
# field, the last action) with the goal from drifting odometry (distance, cos, sin) as three more inputs, on the
# pointgoal worlds (procedural:goal-train: dead ends, aisles, one-door rooms, halls, loops). Its memory is a goal
# map (runtime/goalmap.py): a map of what its rays have seen in the odometry frame; the goal's three values point
# 1.5 m down the way to the goal on it (unseen floor counted free), and 8 more give the nearest obstacle on it per
# bearing sector round the robot within 1.5 m. Reward: 50 per metre of shortest-path progress to the goal
# (privileged), 100 on arrival, -100 on a collision; no wall-following pay. Goals 3-15 m of shortest path from the
# spawn. Kept: latest.pt (the 30-episode best_validation.pt was picked early and scored lower, docs/history.md).
extends: teacher-wall.yaml
task:
  kind: pointgoal
  goal_geodesic_m: [3.0, 15.0]
  goal_reward: 100.0
  wall_follow_reward: 0.0
observation:
  goal_map_lookahead_m: 1.5
  goal_map_sectors: 8
stages:
  - name: maze
    world: maze
    sim: fast
    max_steps: 300000
    target: {metric: collision_free_rate, threshold: 0.95, window: 100}
  - name: goals
    world: procedural:goal-train
    sim: fast
    generator: {every_episodes: 4}
    max_steps: 2500000
    target: {metric: validation_success, world: 'procedural:goal-validation', threshold: 0.97, episodes: 30,
             every_updates: 20, time_limit_s: 180}
