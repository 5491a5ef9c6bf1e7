# student-pointgoal.yaml with its goal map ignoring mixed pixels (issue 36): the shipped teacher driven on the goal map
# of the depth frames (what this student reads, and what its labels in collection read) reaches 67.0% of
# goal-validation 200 against 83.5% on its own range map; the frames' map held phantom obstacles (698 cells the range
# map saw free, results/probe_frame_map.json), resized pixels at depth edges that mix an obstacle with what is behind
# it. Ignoring a pixel whose depth lies strictly between its two neighbours' with a step over 10% each side took the
# teacher on the frames' map to 84.0% (results/probe_teacher_on_frame_map_between.json). One change; judged on
# goal-validation 200 (seed 60, fast, behind the stop) per round against student-pointgoal.yaml's seed 0 run
# (69.5/72.5/72.5%) and the shipped run (63.0/73.0/75.5%).
extends: ../student-pointgoal.yaml
goal_map_mixed_step: 0.1
