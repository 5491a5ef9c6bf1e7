# World 1 of the paper's curriculum: a simple maze. A figure-eight of corridors 1.0-1.5 m wide
# (west leg 1.0 m, the others 1.25 m): long straight runs, left and right turns and two T-junctions.
# Legend: '#' wall, '.' floor, 'S' spawn floor, 'G' goal floor (used by eval). Cell: 0.25 m. 10 x 7 m.
name: maze
description: figure-eight maze, corridors 1.0-1.25 m, no obstacles
cell_m: 0.25
wall_height_m: 2.0
grid: |
  ########################################
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########GGGGG#
  #SSSS#############SSSSS###########GGGGG#
  #SSSS#############SSSSS###########GGGGG#
  #SSSS#############SSSSS###########GGGGG#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSS#############SSSSS###########SSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  #SSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSSS#
  ########################################
obstacles: []
