# The first pointgoal teacher (issue 36): teacher-pointgoal.yaml without memory, the goal itself as its input.
# Seed 0 (23 min here): 57.5% of 200 goal-validation episodes, SPL 0.561, timeouts 34% (trapped in loops and
# one-door rooms); Bug2 43.0% on the same episodes (docs/history.md).
extends: ../teacher-pointgoal.yaml
observation:
  goal_map_lookahead_m: 0.0
  goal_map_sectors: 0
