# teacher-inverse.yaml plus a goal bonus (issue 10). On validation teacher-inverse times out in 14 of 17 halls:
# read with --plot (seeds 11, 12), it heads east, turns back 1.2-1.5 m short of the east wall and laps the hall
# that far off every wall, so it never enters the 0.6 m goal strip. It cannot tell the east wall from the others,
# and progress alone pays 35 for the last 0.7 m against a collision risk at any wall. `goal_reward: 100` (the
# collision penalty's size; one value, not tuned) is paid on reaching the goal, which ends the episode as terminal.
# One change; the same budget and checkpoint pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {goal_reward: 100.0, wall_follow_reward: 0.0}
