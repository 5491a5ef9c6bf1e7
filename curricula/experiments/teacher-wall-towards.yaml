# curricula/teacher-wall.yaml with the wall-following pay gated on the way to the goal (issue 10): paid only while
# the robot faces within 90 deg of the shortest path's descent (task.wall_follow_towards_goal). Read with --plot
# (validation seeds 19, 24), six of teacher-wall's ten validation failures are timeouts, and those in loops are
# shuttles: along a wall, a U-turn at a corner or an obstacle, back along the wall, another U-turn. Driving back
# along a wall pays +1.0 a step for wall following against -1.1 for progress, so a shuttle costs almost nothing.
# One change; the same stages, budget and checkpoint pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {wall_follow_towards_goal: true}
