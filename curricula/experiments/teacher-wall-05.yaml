# teacher-wall.yaml with the wall term's distance at 0.5 m instead of 0.4 m (issue 10): the tent pays from
# 0.25 to 0.75 m, so the robot keeps farther from whatever stands along the walls (the shipped student's test-split
# collisions are mostly low bricks). The hall's goal strip is 0.6 m deep, so the peak is still inside it.
# One change; the same stages, budget and checkpoint pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {wall_follow_m: 0.5}
