# curricula/teacher-wall-towards.yaml with a cost of 0.5 per step (task.step_penalty; issue 10). With wall following
# paid only towards the goal, teacher-wall's shuttles became stops in front of the obstacles it had turned at
# (validation seeds 22, 24): standing still costs nothing. Now a stop costs 0.5 a step, a shuttle 1.6 (progress
# -1.1), driving on along a wall earns 1.6. One change to teacher-wall-towards; the same stages, budget and pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {wall_follow_towards_goal: true, step_penalty: 0.5}
