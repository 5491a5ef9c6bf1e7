# student-expert.yaml with the expert going on the way the robot faces (expert_behind_m: the floor behind the
# robot, a 1 m half disc, costs as much as the band along the walls; replanned every 0.5 s): where both ways
# lead to the goal, the expert's choice no longer depends on the goal the student cannot see, and it turns back
# only at a dead end.
# DAgger of the map expert (evaluation/baselines.py GoalFieldExpert: the map planner's cost-to-go field, 100% on
# validation) into the paper's CNN on single frames. The expert sees what the camera does not (map, pose, goal);
# the student learns what of its way on shows in depth. The same budget and schedule as student-progress.yaml
# (6 rounds of 30k frames, the last three driven by the student alone): the teacher row of the ablation.
# Collection and validation on the fast backend; held-out evaluation on PyBullet.
teacher: expert
expert_behind_m: 1.0
worlds: [maze, corridor, procedural:train]
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
epochs: 3
lr: 1.0e-3
batch_size: 256
validation_world: procedural:validation
validation_episodes: 30
validation_time_s: 180
sim: fast
seed: 0
task: {max_episode_steps: 1000}
