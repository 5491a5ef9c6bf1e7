# curricula/student-wall-planes.yaml with past-motion dropout (ChauffeurNet, Bansal et al. 2018), teacher-wall:
# with its previous command in view the student of teacher-wall timed out less than the shipped one (12.0% against
# 16.0% of 200 fresh validation episodes) and collided twice as often (11.5% against 5.5%, bricks 15): it kept
# doing what it did where a brick called for a turn. Here half the frames of every fit have the command planes
# zeroed, so the turn must also be read from the frame. One change against the planes row; one value, not tuned.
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
