# The pointgoal student (issue 36): student-early.yaml's DAgger (two rounds of 40k frames, log grayscale, the
# previous command as planes with past-motion dropout) of the pointgoal teacher (curricula/teacher-pointgoal.yaml),
# on the pointgoal worlds; the goal from drifting odometry comes as three more planes. Validated on goal-validation.
# Its teacher: runs/teacher-pointgoal.pt, the best_validation.pt of a teacher-pointgoal.yaml run (the first one is
# committed in checkpoints/runs/teacher-pointgoal-seed0/); or pass --teacher. Seed 0 (13 min here), round 1 behind the
# stop and arc check: 53.5% of 200 goal-validation episodes, SPL 0.509 (its teacher 57.5%, Bug2 43.0%).
extends: student-early.yaml
teacher: runs/teacher-pointgoal.pt
worlds: [procedural:goal-train, procedural:goal-train, maze]
validation_world: procedural:goal-validation
task:
  kind: pointgoal
  goal_geodesic_m: [3.0, 15.0]
  max_episode_steps: 1000
