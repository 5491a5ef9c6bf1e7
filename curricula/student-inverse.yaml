# DAgger of the inverse-depth teacher (curricula/teacher-inverse.yaml, checkpoints/teacher-inverse.pt) into the
# paper's CNN on single frames: the schedule of the shipped student (curricula/student-progress.yaml: 6 rounds of
# 30k frames, the last three driven by the student alone), so the two rows differ only in their teacher.
# Collection and validation on the fast backend; held-out evaluation on PyBullet.
teacher: checkpoints/teacher-inverse.pt
worlds: [maze, corridor, procedural:train]
rounds: 6
frames_per_round: 30000
beta: [1.0, 0.5, 0.25, 0.0, 0.0, 0.0]
epochs: 3
lr: 1.0e-3
batch_size: 256
validation_world: procedural:validation
validation_episodes: 30
validation_time_s: 180
sim: fast
seed: 0
task: {max_episode_steps: 1000}
