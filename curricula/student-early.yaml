# curricula/student-wall-planes-dropout.yaml stopped after its first two rounds (round 0: the teacher drives; round 1:
# teacher and student mixed at beta 0.5). On the 200 validation episodes behind the 0.4 m safety stop (seeds 60-259,
# fast backend), the students of the 8-round file were picked by their 30-episode checks from rounds 1-7. Two of
# them came from round 1: 86.5% (the shipped student) and 87.5% (the first from-scratch run). The other five came
# from rounds 3-7: 74.5-81.5%. Rounds 0 and 1 of the 2026-12-17 three-teacher run's students scored 82.0 / 73.0%
# (seed 0) and 85.5% (seed 1, round 1), where their picked rounds 6 and 3 scored 74.5 and 75.5%. A student costs
# 3.6 min here instead of 25, so `make train` picks over both rounds of three seeds on those 200 episodes.
# One change against the 8-round file: the rounds.
teacher: checkpoints/teacher-wall.pt
worlds: [maze, corridor, procedural:train]
rounds: 2
frames_per_round: 40000
beta: [1.0, 0.5]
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
