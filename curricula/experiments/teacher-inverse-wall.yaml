# A second phase for teacher-inverse with a wall-following shaping term (issue 10): run with `depthnav train
# curricula/teacher-inverse-wall.yaml --init checkpoints/teacher-inverse.pt`. Plotted on validation, teacher-inverse
# laps a hall 1-1.5 m off its walls and turns back 1.5 m short of the east wall, so it never enters the goal strip
# (0.6 m deep); a goal bonus, hall-heavy worlds, 6 m ranges and heading memory did not change that. This pays
# driving along any wall at 0.4 m (task.wall_follow_reward: 0.5 per step at full speed, against progress's 1.1),
# the memoryless hand rule. The worlds, encoding, reward and checkpoint pick of teacher-inverse-goal.yaml's phase
# without the goal bonus; 1.2 M steps.
extends: ../teacher-wall.yaml
stages:
- name: generated
  world: procedural:train
  generator: {every_episodes: 4}
  max_steps: 1200000
  target: {metric: validation_success, threshold: 0.95, episodes: 30, every_updates: 20, time_limit_s: 180}
ppo: {threads: 1}
task: {wall_follow_reward: 0.5}
