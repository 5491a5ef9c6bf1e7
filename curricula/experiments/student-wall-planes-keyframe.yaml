# curricula/student-wall-planes-dropout.yaml (the shipped student) with keyframe weighting (Wen et al., ICML 2021:
# "Keyframe-focused visual imitation learning", against copycat students). Measured on the shipped student's 29 brick
# collisions on 400 validation episodes (results/probe_bricks.py): in the last 1.2 s the brick is 0.25-0.5 m ahead and
# in view, teacher-wall on the same states says stop and turn (v ~0, w +0.5 rad/s), and the student drives on at
# 0.2 m/s as it just did. Such frames are ~1% of an aggregate where repeating the previous command is right; here a
# frame's error weighs 1 + 50 x |label - previous command|^2 (scaled as the planes: a stop and full turn from a straight
# run weighs ~80, the median frame 1.03). One change against the shipped recipe; one value, not tuned.
extends: ../student-wall-planes-dropout.yaml
keyframe_weight: 50
