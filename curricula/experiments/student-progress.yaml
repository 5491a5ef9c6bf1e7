# DAgger of the progress teacher (curricula/teacher-progress.yaml, checkpoints/teacher-progress.pt, no temporal
# context) into the paper's CNN on single frames: the same budget and schedule as student-history.yaml (6 rounds
# of 30k frames, the last three driven by the student alone), so the two are the +- frame stack rows of the
# ablation. Collection and validation on the fast backend; held-out evaluation on PyBullet.
extends: ../student-table2.yaml
teacher: checkpoints/teacher-progress.pt
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
preprocess: {encoding: linear}
