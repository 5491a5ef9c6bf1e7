# curricula/student-wall-planes-dropout.yaml with DART noise while collecting (curricula/student-wall-dart.yaml's
# 0.3 w_max, held 5 steps). The planes with dropout halved the timeouts on 400 fresh validation episodes (6.0%
# against the shipped student's 13.0%; success 84.5% against 78.2%) and kept its brick collisions (29 of 400);
# DART had the fewest brick collisions of the students (19 of 400 against 26). One change against the dropout row;
# the noise is DART's own value, not tuned.
extends: ../student-wall-planes-dropout.yaml
turn_noise: 0.3
