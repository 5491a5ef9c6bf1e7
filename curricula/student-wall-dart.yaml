# curricula/student-wall.yaml with DART noise while collecting (issue 10): the executed turn rate drifts by a
# Gaussian of 0.3 w_max, drawn anew every 5 steps (0.5 s), whoever drives (teacher or student), so the rounds
# also visit the states a drift towards an obstacle or a wall leads to; every frame is still labelled with
# the teacher's action on the state it shows (Laskey et al., CoRL 2017). One change; one value, not tuned.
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
turn_noise: 0.3
turn_noise_hold: 5
