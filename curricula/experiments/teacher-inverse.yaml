# teacher-progress-only.yaml with the ranges encoded as inverse depth (issue 10). Read step by step (validation
# seeds 3, 6, 8), teacher-progress-only's collisions are the depth rule firing on an obstacle at the edge of the
# view at 0.26-0.29 m range while the policy turns towards it: the rule is on optical-axis depth, so an edge ray
# (43.5 deg) crosses it at 0.28 m and the centre at 0.2 m, and on range / 4 m that is 0.065-0.07 of a [0, 1]
# input. `range_encoding: inverse_depth` feeds 0.2 m / (range * cos(angle)): 1 at the rule's threshold on every
# ray, 0.5 at twice it. One change; the same budget and checkpoint pick.
extends: ../teacher-wall.yaml
ppo: {threads: 1}
task: {wall_follow_reward: 0.0}
