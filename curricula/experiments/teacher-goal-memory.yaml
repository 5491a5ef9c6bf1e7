# teacher-goal.yaml with a memory of its own heading (issue 10): `observation.heading_memory_s: [3, 10]` appends
# the heading change over the last 3 s and 10 s, summed from its executed turn rates. Read with --plot, the
# teachers' hall timeouts are U-turns: heading east, they meet an obstacle, turn to avoid it and keep turning,
# because a hall's middle looks the same facing east or west and nothing within view gives back the old
# heading. A probe of whether memory of the heading is what halls need: the depth student cannot take this
# input yet (its CNN and the export have no vector input). One change against teacher-goal.yaml.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {goal_reward: 100.0, wall_follow_reward: 0.0}
observation:
  heading_memory_s: [3.0, 10.0]
