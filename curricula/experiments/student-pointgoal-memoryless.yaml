# The first pointgoal student (issue 36): student-pointgoal.yaml in two rounds (teacher share 1.0, 0.5) of the
# memoryless teacher (teacher-pointgoal-memoryless.yaml, seed 0, its best_validation.pt). Seed 0, round 1 behind
# the stop and arc check: 53.5% of 200 goal-validation episodes, SPL 0.509 (its teacher 57.5%, Bug2 43.0%).
extends: ../student-pointgoal.yaml
teacher: runs/teacher-pointgoal-memoryless.pt
rounds: 2
beta: [1.0, 0.5]
