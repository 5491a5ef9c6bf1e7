# teacher-lr.yaml without the paper's motion term (issue 10, step 1: a teacher that stops colliding).
# teacher-lr's collisions (validation seeds 8, 10, 11, read step by step) are the depth rule firing on an
# obstacle at the edge of the field of view: it drives past at ~0.2 m with |w| < 0.1 while the edge rays fall
# from 0.6 to 0.26 m. The paper's motion term v / (|w| + 0.1) halves its pay at |w| = 0.1, so turning away
# costs more than the risk it removes. Here the teacher is paid only for shortest-path progress (50 per metre,
# ~1.1 per step at full speed) and loses 100 on a collision: the simple progress reward with termination on
# infractions that scaled best in CaRL (arXiv 2504.17838). The student still imitates actions only; its
# own reward (for PPO fine-tuning) stays the paper's. Same budget and checkpoint pick as teacher-lr.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {wall_follow_reward: 0.0}
observation: {range_encoding: distance}
