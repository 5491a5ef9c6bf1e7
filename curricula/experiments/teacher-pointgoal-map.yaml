# The pointgoal teacher with a map as memory (issue 36): teacher-pointgoal.yaml's ranges teacher, its goal input
# the point 1.5 m down the way to the goal on a map of what its rays have seen (runtime/goalmap.py; unseen floor
# counted free), so a dead end it has looked into, or the near side of an island, sends it round.
extends: ../teacher-pointgoal.yaml
observation:
  goal_map_lookahead_m: 1.5
