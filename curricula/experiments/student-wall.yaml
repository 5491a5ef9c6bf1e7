# curricula/student-inverse-log-long.yaml with the wall-following teacher (curricula/teacher-wall.yaml, issue 10):
# the same DAgger schedule (8 rounds of 40k frames, the last five driven by the student), encoding, epochs and
# pick (the best round on 30 validation episodes). One change: the teacher.
extends: ../student-table2.yaml
rounds: 8
