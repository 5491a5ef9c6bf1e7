# curricula/student-inverse-log.yaml with a longer DAgger schedule (issue 10: the student collides in 13% of
# validation episodes where its teacher does in 2%, bricks first): 8 rounds of 40k frames instead of 6 of 30k
# (320k frames against 180k), the last five driven by the student alone. The same teacher, encoding, epochs
# and pick (the best round on 30 validation episodes). One change: the data.
extends: ../student-table2.yaml
teacher: checkpoints/teacher-inverse.pt
rounds: 8
