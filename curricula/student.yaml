# DAgger (issue 10, step 2): the paper's depth CNN imitates the privileged ranges teacher
# (curricula/teacher.yaml) on exactly the deploy pipeline's input. Each round the student drives
# (the teacher's action with probability beta), every frame is labelled with the teacher's action,
# and the student is refit on all rounds' frames. student.pt is the round with the best success on
# the validation split (procedural:validation); unseen and the test split are never used here.
teacher: checkpoints/teacher.pt
worlds: [maze, corridor, procedural:train]
rounds: 4
frames_per_round: 25000
beta: [1.0, 0.5, 0.25, 0.0]
epochs: 3
lr: 1.0e-3
batch_size: 256
validation_world: procedural:validation
validation_episodes: 20
validation_time_s: 120
seed: 0
task: {max_episode_steps: 1000}
