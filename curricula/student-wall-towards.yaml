# curricula/student-wall.yaml with the teacher whose wall-following pay is gated on the way to the goal
# (curricula/teacher-wall-towards.yaml, issue 10): the same DAgger schedule, encoding, epochs and pick. One change:
# the teacher.
teacher: checkpoints/teacher-wall-towards.pt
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
