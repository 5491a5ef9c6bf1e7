# curricula/student-wall.yaml with DART noise while collecting (issue 10): the executed turn rate drifts by a
# Gaussian of 0.3 w_max, drawn anew every 5 steps (0.5 s), whoever drives (teacher or student), so the rounds
# also visit the states a drift towards an obstacle or a wall leads to; every frame is still labelled with
# the teacher's action on the state it shows (Laskey et al., CoRL 2017). One change; one value, not tuned.
extends: ../student-table2.yaml
rounds: 8
turn_noise: 0.3
