# curricula/student-inverse-log.yaml with a longer DAgger schedule (issue 10: the student collides in 13% of
# validation episodes where its teacher does in 2%, bricks first): 8 rounds of 40k frames instead of 6 of 30k
# (320k frames against 180k), the last five driven by the student alone. The same teacher, encoding, epochs
# and pick (the best round on 30 validation episodes). One change: the data.
teacher: checkpoints/teacher-inverse.pt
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
