# teacher-lr.yaml plus a privileged clearance term (issue 10, step 1: a teacher that stops colliding).
# teacher-lr's training episodes collided at the same ~45% from 0.3 M to 2.7 M steps (boxes, bricks, people
# and walls alike) while its entropy fell from 0.3 to -3: the -100 of a collision alone did not teach it to
# keep away. Here every step within 0.3 m of a wall or obstacle (its circumscribed circle, from the map, in
# any direction) costs up to 1 (motion pays up to 2.2 per step, progress ~1.1). One value, not tuned; the
# same budget and checkpoint pick as teacher-lr, so the two compare on validation.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {motion_reward: 1.0, clearance_penalty: 1.0, clearance_m: 0.3, wall_follow_reward: 0.0}
observation: {range_encoding: distance}
