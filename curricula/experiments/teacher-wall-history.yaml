# teacher-wall.yaml with temporal context (issue 10): the ranges of steps t, t-5, t-10, t-15 (1.5 s, newest
# first) stacked, as curricula/teacher-history.yaml did before wall following. Why: teacher-wall's timeouts are
# U-turns at 0.55-0.8 m gaps beside obstacles and circling in halls; an obstacle being passed leaves the 87 deg
# field while it is still beside the robot, and a memoryless policy cannot know it is clear. teacher-history,
# on the progress reward, had cut timeouts (21.7% against 36.7%). One change; the same stages, budget and pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
observation: {history: 4, history_stride: 5}
