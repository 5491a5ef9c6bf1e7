# student-pointgoal-centres.yaml without the mixed-pixel rule (issue 36): at the pixel centres the far floor lands where
# the goal map's geometry models it, so the phantom ring the rule mostly removed in simulation is gone; what the rule
# still drops is real edge mixes and walls seen along their length (a candidate cause of the unseen loss). One change
# against student-pointgoal-centres.yaml (rounds 82.0 / 83.5 / 86.0% of goal-validation 200, seed 0), judged on the same
# episodes (seed 60, fast, behind the stop) and on the training worlds maze and corridor in pointgoal mode.
extends: student-pointgoal-centres.yaml
goal_map_mixed_step: 0.0
