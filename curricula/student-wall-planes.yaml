# curricula/student-wall.yaml with the previous command as input (issue 10, step 4): two constant planes after
# the frame hold the last executed (v / v_max, w / w_max), as the teacher's last_action does for it, so the
# student can imitate a teacher that leans on what it did last (teacher-wall with that input frozen at zero:
# 83.3% -> 61.7% on validation; seed 1: 78.3% -> 20.0%). One change against student-wall.yaml, plus the
# teacher: teacher-wall-hard, the best teacher on 200 fresh validation episodes (86.0%).
# Copycat risk (de Haan et al. 2019): the last five rounds are driven by the student alone.
teacher: checkpoints/teacher-wall-hard.pt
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
