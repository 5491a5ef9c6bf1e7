# curricula/student-wall-planes-dropout.yaml (the shipped student) with keyframe weighting (Wen et al., ICML 2021:
# "Keyframe-focused visual imitation learning", against copycat students). Measured on the shipped student's 29 brick
# collisions on 400 validation episodes (results/probe_bricks.py): in the last 1.2 s the brick is 0.25-0.5 m ahead and
# in view, teacher-wall on the same states says stop and turn (v ~0, w +0.5 rad/s), and the student drives on at
# 0.2 m/s as it just did. Such frames are ~1% of an aggregate where repeating the previous command is right; here a
# frame's error weighs 1 + 50 x |label - previous command|^2 (scaled as the planes: a stop and full turn from a straight
# run weighs ~80, the median frame 1.03). One change against the shipped recipe; one value, not tuned.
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
keyframe_weight: 50
