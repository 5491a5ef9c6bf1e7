# The pointgoal student (issue 36): student-early.yaml's DAgger (two rounds of 40k frames, log grayscale, the
# previous command as planes with past-motion dropout) of the pointgoal teacher (curricula/teacher-pointgoal.yaml),
# on the pointgoal worlds; the goal from drifting odometry comes as three more planes. Validated on goal-validation.
# Not yet measured: the first run is in progress (docs/history.md).
extends: student-early.yaml
teacher: runs/teacher-pointgoal.pt
worlds: [procedural:goal-train, procedural:goal-train, maze]
validation_world: procedural:goal-validation
task:
  kind: pointgoal
  goal_geodesic_m: [3.0, 15.0]
  max_episode_steps: 1000
