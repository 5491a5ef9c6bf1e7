# The shipped method on the Table 2 budget (sweeps/table2-distill.yaml): the student recipe cut to four rounds of
# 40k frames, no command planes; rows change only the preprocessing and sensor holes.
# ~11 min a trial here.
extends: student-wall-planes-dropout.yaml
rounds: 4
action_planes: false
action_dropout: 0.0
