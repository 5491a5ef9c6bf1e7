# teacher-pointgoal-map.yaml with the goal map's 8 sectors as input too: per bearing sector round the robot, the
# nearest obstacle the map holds within 1.5 m, so it knows the wall beside it it no longer sees (issue 36).
extends: teacher-pointgoal-map.yaml
observation:
  goal_map_sectors: 8
