# World 2 of the paper's curriculum: a 1.5 m corridor ring (13 x 6 m) with obstacles of the paper's
# four classes: people (0.5 m wide, 1.7 m tall), cabinets, cardboard boxes and bricks (low, 0.1 m).
# Every obstacle moves up to jitter_m from its place each episode (from the episode seed).
name: corridor
description: 1.5 m corridor ring with people, cabinets, boxes and bricks
cell_m: 0.25
wall_height_m: 2.0
grid: |
  ####################################################
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSS######################################SSSSSS#
  #SSSSSS######################################SSSSSS#
  #SSSSSS######################################SSSSSS#
  #SSSSSS######################################GGGGGG#
  #SSSSSS######################################GGGGGG#
  #SSSSSS######################################GGGGGG#
  #SSSSSS######################################GGGGGG#
  #SSSSSS######################################SSSSSS#
  #SSSSSS######################################SSSSSS#
  #SSSSSS######################################SSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  ####################################################
obstacles:
  - {kind: person, at: [3.0, 1.1], jitter_m: 0.35}
  - {kind: cabinet, at: [5.5, 0.5], yaw_deg: 0, jitter_m: 0.1}
  - {kind: box, at: [7.5, 1.2], yaw_deg: 20, jitter_m: 0.3}
  - {kind: brick, at: [9.5, 0.9], yaw_deg: 90, jitter_m: 0.35}
  - {kind: person, at: [12.0, 2.5], jitter_m: 0.35}
  - {kind: box, at: [11.8, 4.0], jitter_m: 0.3}
  - {kind: cabinet, at: [9.0, 5.5], yaw_deg: 0, jitter_m: 0.1}
  - {kind: brick, at: [6.5, 5.0], jitter_m: 0.35}
  - {kind: person, at: [4.0, 4.9], jitter_m: 0.35}
  - {kind: box, at: [1.0, 3.5], yaw_deg: 45, jitter_m: 0.3}
  - {kind: brick, at: [1.0, 2.2], jitter_m: 0.35}
