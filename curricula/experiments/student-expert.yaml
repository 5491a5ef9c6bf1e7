# DAgger of the map expert (evaluation/baselines.py GoalFieldExpert: the map planner's cost-to-go field, 100% on
# validation) into the paper's CNN on single frames. The expert sees what the camera does not (map, pose, goal);
# the student learns what of its way on shows in depth. The same budget and schedule as student-progress.yaml
# (6 rounds of 30k frames, the last three driven by the student alone): the teacher row of the ablation.
# Collection and validation on the fast backend; held-out evaluation on PyBullet.
extends: ../student-table2.yaml
teacher: expert
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
preprocess: {encoding: linear}
