# curricula/teacher-pointgoal.yaml with a cost of 0.1 per control step (task.step_penalty), so standing still is not
# free: the pointgoal teacher stood still for 10 s or more before 9 of its 33 failures on goal-validation 200 (4
# collisions, 5 timeouts), with the goal's way behind or beside it (a probe, results/probe_standstill.py). 0.1 a step
# is a tenth of the progress pay at full speed; a collision (-100) costs as much as 1,000 steps of standing.
# Seed 0, stopped at 1.10 M steps: goal-validation 200 75.0% (baseline 83.5%), collisions 16.5%, and more failures
# after standing still (8 collisions, 10 timeouts against 4 and 5): dropped.
extends: ../teacher-pointgoal.yaml
task:
  step_penalty: 0.1
