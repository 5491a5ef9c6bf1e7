# DAgger (issue 10, step 2): the paper's depth CNN imitates the privileged ranges teacher
# (curricula/teacher.yaml) on exactly the deploy pipeline's input. Each round the student drives
# (the teacher's action with probability beta), every frame is labelled with the teacher's action,
# and the student is refit on all rounds' frames. student.pt is the round with the best success on
# the validation split (procedural:validation); unseen and the test split are never used here.
extends: ../student-table2.yaml
teacher: checkpoints/teacher.pt
frames_per_round: 25000
validation_episodes: 20
validation_time_s: 120
sim: pybullet
preprocess: {encoding: linear}
