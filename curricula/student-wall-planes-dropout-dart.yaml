# curricula/student-wall-planes-dropout.yaml with DART noise while collecting (curricula/student-wall-dart.yaml's
# 0.3 w_max, held 5 steps). The planes with dropout halved the timeouts on 400 fresh validation episodes (6.0%
# against the shipped student's 13.0%; success 84.5% against 78.2%) and kept its brick collisions (29 of 400);
# DART had the fewest brick collisions of the students (19 of 400 against 26). One change against the dropout row;
# the noise is DART's own value, not tuned.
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
turn_noise: 0.3
turn_noise_hold: 5
