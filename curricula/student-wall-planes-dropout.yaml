# The shipped student's recipe: DAgger of checkpoints/teacher-wall.pt into the paper's CNN (log grayscale, the
# previous command as two input planes, past-motion dropout 0.5), 8 rounds of 40k frames on the fast backend,
# ~25 min here. checkpoints/student.pt is its seed 1 (round 1) behind the safety stop and arc check.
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
action_planes: true
action_dropout: 0.5
