# DAgger of the inverse-depth teacher (curricula/teacher-inverse.yaml, checkpoints/teacher-inverse.pt) into the
# paper's CNN on single frames: the schedule of the shipped student (curricula/student-progress.yaml: 6 rounds of
# 30k frames, the last three driven by the student alone), so the two rows differ only in their teacher.
# Collection and validation on the fast backend; held-out evaluation on PyBullet.
extends: ../student-table2.yaml
teacher: checkpoints/teacher-inverse.pt
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
preprocess: {encoding: linear}
