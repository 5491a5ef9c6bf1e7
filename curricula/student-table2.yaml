# The shipped method on a Table 2 budget (issue 12): curricula/student-wall.yaml cut to its first four rounds
# (40k frames each, beta 1, 0.5, 0.25, 0), where the shipped run's 30-episode checks had reached 73, 77, 83 and 87%
# (checkpoints/student.metrics.csv): ~10 min a trial here instead of ~27. Rows of sweeps/table2-distill.yaml change
# the student's preprocessing and sensor holes only; the teacher (ranges) is the same for every row.
teacher: checkpoints/teacher-wall.pt
worlds: [maze, corridor, procedural:train]
rounds: 4
frames_per_round: 40000
beta: [1.0, 0.5, 0.25, 0.0]
epochs: 3
lr: 1.0e-3
batch_size: 256
validation_world: procedural:validation
validation_episodes: 30
validation_time_s: 180
sim: fast
seed: 0
task: {max_episode_steps: 1000}
preprocess: {encoding: log}
