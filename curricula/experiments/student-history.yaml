# DAgger of the temporal-context teacher (curricula/teacher-history.yaml) into the paper's CNN with the same
# context: the depth frames of steps t, t-5, t-10, t-15 as four input channels (the student takes the
# teacher's observation.history). More rounds than student.yaml, the last three driven by the student alone
# (beta 0), against the copycat problem of imitation with history (de Haan et al. 2019): the student must
# recover from its own mistakes, not repeat the action it reads from frame differences.
# Collection and validation run on the fast backend (fastsim.py, validated against PyBullet); held-out
# evaluation runs on PyBullet.
extends: ../student-table2.yaml
teacher: checkpoints/teacher-history.pt
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
preprocess: {encoding: linear}
