# teacher-wall.yaml plus the clearance term (issue 10): task.clearance_penalty 1.0 per step, scaled by
# 1 - gap / 0.25 m, while the robot's circumscribed circle is within 0.25 m of a wall or obstacle on the map.
# Why: 15 of the shipped student's 20 test-split collisions, and 2 of its teacher's 3 validation collisions, are
# low bricks. At the wall term's 0.4 m the circle is 0.29 m from the wall, so wall following costs nothing; only
# passing near obstacles (or closer to a wall) does. One change; the same stages, budget and checkpoint pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {clearance_penalty: 1.0}
