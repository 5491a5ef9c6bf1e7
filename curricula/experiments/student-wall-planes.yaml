# curricula/student-wall.yaml with the previous command as input (issue 10, step 4): two constant planes after
# the frame hold the last executed (v / v_max, w / w_max), as the teacher's last_action does for it, so the
# student can imitate a teacher that leans on what it did last (teacher-wall with that input frozen at zero:
# 83.3% -> 61.7% on validation; seed 1: 78.3% -> 20.0%). One change against student-wall.yaml, plus the
# teacher: teacher-wall-hard, the best teacher on 200 fresh validation episodes (86.0%).
# Copycat risk (de Haan et al. 2019): the last five rounds are driven by the student alone.
extends: ../student-wall-planes-dropout.yaml
teacher: checkpoints/teacher-wall-hard.pt
action_dropout: 0.0
