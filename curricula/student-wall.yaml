# curricula/student-inverse-log-long.yaml with the wall-following teacher (curricula/teacher-wall.yaml, issue 10):
# the same DAgger schedule (8 rounds of 40k frames, the last five driven by the student), encoding, epochs and
# pick (the best round on 30 validation episodes). One change: the teacher.
teacher: checkpoints/teacher-wall.pt
worlds: [maze, corridor, procedural:train]
rounds: 8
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
