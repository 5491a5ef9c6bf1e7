# Test world: used for no training and no tuning. An irregular 12 x 9 m loop with legs of
# other widths (south 1.75 m, east and north-east 1.25 m, west and north-west 1.0 m), other turns, a 0.75 m narrow passage on the east leg,
# a dark wall ('D', stereo depth fails on it) and a reflective wall ('R'), and the four obstacle
# classes placed differently from the corridor. Episodes spawn in the south-west; the goal is the
# top of the middle jog, reachable both ways round the loop. Obstacles leave a gap of at least
# 0.6 m beside them (checked with the map planner: a ground-truth path exists from every spawn).
name: unseen
description: irregular loop with a narrow passage, dark and reflective walls, obstacles of every class
cell_m: 0.25
wall_height_m: 2.0
grid: |
  ################################################
  ####################GGGG.......................#
  ####################GGGG.......................#
  ####################GGGG.......................#
  ####################GGGG.......................#
  ####################GGGG.......................#
  ####################....##################.....#
  ####################....##################.....#
  ####################....##################.....#
  ####################....##################.....#
  ####################....##################.....#
  ####################....##################.....#
  ####################....####################...R
  ####################....####################...R
  #.......................####################...R
  #.......................####################...R
  #.......................####################...R
  #.......................####################...R
  #....#####################################.....R
  #....#####################################.....R
  #....#####################################.....R
  #....#####################################.....R
  #....#####################################.....R
  #....#####################################.....R
  #....#####################################.....#
  #....#####################################.....#
  #....#####################################.....#
  #....###DDDDDDDDDDDD######################.....#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  #SSSSSSSSSSSSSSSSSSS...........................#
  ################################################
obstacles:
  - {kind: person, at: [7.0, 1.0], jitter_m: 0.3}
  - {kind: box, at: [9.0, 1.6], yaw_deg: 30, jitter_m: 0.15}
  - {kind: brick, at: [11.5, 3.0], yaw_deg: 0, jitter_m: 0.1}
  - {kind: cabinet, at: [11.45, 7.0], yaw_deg: 90, jitter_m: 0.05, surface: reflective}
  - {kind: person, at: [8.5, 8.45], jitter_m: 0.1}
  - {kind: box, at: [3.0, 5.3]}
  - {kind: brick, at: [1.1, 3.5], yaw_deg: 90, jitter_m: 0.05}
  - {kind: cabinet, at: [0.55, 1.0], yaw_deg: 90, jitter_m: 0.05, surface: dark}
