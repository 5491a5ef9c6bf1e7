# curricula/student-inverse.yaml with the near-range grayscale (preprocess.encoding: log, runtime/preprocess.py):
# the student of teacher-inverse collides in 30-40% of its validation episodes where the teacher does in 2%. On the
# paper's linear scale 0.2-2 m, where obstacles matter, take gray levels 7-70 and the training noise (std 15 levels)
# is 0.43 m; on the log scale they take 41-178 and the noise is 6 cm at 0.3 m. One change; the same teacher and
# schedule. The export contract carries the encoding, so the runtime applies it on the robot.
extends: ../student-table2.yaml
teacher: checkpoints/teacher-inverse.pt
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
