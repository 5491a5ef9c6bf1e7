# teacher-pointgoal.yaml without the goal map's sectors: the goal input down the way on the map, nothing of the
# map round the robot. Seed 0: 78.5% of 200 goal-validation episodes, collisions 14.0% (with the sectors 83.5%,
# 8.5%). At commit 03f8cbd (the way on the map planner's costs, hugging walls) it reached 75.0%, collisions 16.5%.
extends: ../teacher-pointgoal.yaml
observation:
  goal_map_sectors: 0
