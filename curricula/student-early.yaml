# make train's students: student-wall-planes-dropout.yaml stopped after its first two rounds (the later rounds,
# driven by the student alone, lost 6-10 points on validation behind the stop). ~3 min a seed here.
extends: student-wall-planes-dropout.yaml
rounds: 2
beta: [1.0, 0.5]
